// The object's colour texture T, looked up at (s, t) = offset + repeat ⊙ uv.
#if defined(USE_TEXTURE) || defined(LAYER_UV)
uniform vec4 u_texture_st;      // xy: repeat, zw: offset (the uv layer shows this lookup too)
#endif
#ifdef USE_TEXTURE
#ifdef TEXTURE_IMAGE
uniform sampler2D u_texture_map;    // GL_SRGB8_ALPHA8 (decoded to linear) under ENCODING_SRGB
uniform vec2 u_texture_mirror;      // 1 per coordinate where wrap = "mirror"
#else
uniform float u_texture_scale;
uniform vec3 u_texture_color0;
uniform vec3 u_texture_color1;
uniform int u_texture_seed;
#endif

// dx, dy: screen-space derivatives of st (the mip level; the same for mirror's fold).
vec3 texture_value(vec2 st, vec2 dx, vec2 dy) {
#if defined(TEXTURE_IMAGE)
    return textureGrad(u_texture_map, fold_mirror(st, u_texture_mirror), dx, dy).rgb;
#elif defined(TEXTURE_CHECKER)
    return procedural_checker(st, u_texture_scale, u_texture_color0, u_texture_color1);
#elif defined(TEXTURE_STRIPES)
    return procedural_stripes(st, u_texture_scale, u_texture_color0, u_texture_color1);
#elif defined(TEXTURE_FAKE_SPHERE)
    return procedural_fake_sphere(st);
#elif defined(TEXTURE_NOISE)
    return procedural_noise(st, u_texture_scale, u_texture_color0, u_texture_color1, u_texture_seed);
#endif
}
#endif
