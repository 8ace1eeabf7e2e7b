// The emission map E: the emission term is k_e ⊙ E(s, t), (s, t) = offset + repeat ⊙ uv. Under it
// u_ambient_term holds k_a ⊙ (I_a + Σ A_i) alone, and k_e comes here.
#ifdef USE_EMISSION_MAP
uniform vec3 u_emission_k;          // k_e, the material's emission
uniform vec4 u_emission_st;         // xy: repeat, zw: offset
#ifdef EMISSION_MAP_IMAGE
uniform sampler2D u_emission_map;   // GL_SRGB8_ALPHA8 (decoded to linear) under ENCODING_SRGB, as a colour texture
uniform vec2 u_emission_mirror;
#else
uniform float u_emission_scale;
uniform vec3 u_emission_color0;
uniform vec3 u_emission_color1;
uniform int u_emission_seed;
#endif

vec3 emission_value(vec2 st, vec2 dx, vec2 dy) {
#if defined(EMISSION_MAP_IMAGE)
    return textureGrad(u_emission_map, fold_mirror(st, u_emission_mirror), dx, dy).rgb;
#elif defined(EMISSION_MAP_CHECKER)
    return procedural_checker(st, u_emission_scale, u_emission_color0, u_emission_color1);
#elif defined(EMISSION_MAP_STRIPES)
    return procedural_stripes(st, u_emission_scale, u_emission_color0, u_emission_color1);
#elif defined(EMISSION_MAP_FAKE_SPHERE)
    return procedural_fake_sphere(st);
#elif defined(EMISSION_MAP_NOISE)
    return procedural_noise(st, u_emission_scale, u_emission_color0, u_emission_color1, u_emission_seed);
#endif
}
#endif
