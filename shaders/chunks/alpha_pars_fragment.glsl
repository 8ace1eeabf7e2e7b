// The colour image's alpha, where it shapes the surface: cut-outs (a texture's alpha_cutoff) and
// blending (an object's blend, BLEND_TEXTURE).
//
// Cut-outs: the surface is absent where the alpha, read at the image's full resolution with the
// texture's own addressing and filter, is below the cutoff. The same test runs in the main pass, the
// depth pass and the planar masks, so a hole lets light through where it shows the background (the
// reference decides it at level 0 too).
//
// Blending: α = opacity × (the alpha filtered as the colour is, under BLEND_TEXTURE); the framebuffer
// composites α·I + (1 − α)·behind (passes/main_pass.py draws blended objects last, farthest first).
#if defined(USE_ALPHA_CUTOFF) || defined(BLEND_TEXTURE)
#if !(defined(USE_TEXTURE) && defined(TEXTURE_IMAGE))
uniform sampler2D u_texture_map;
uniform vec2 u_texture_mirror;
#endif
#if !(defined(USE_TEXTURE) || defined(LAYER_UV))
uniform vec4 u_texture_st;
#endif
#endif

#ifdef USE_ALPHA_CUTOFF
uniform float u_alpha_cutoff;

void alpha_cutoff_test(vec2 uv) {
    vec2 st = u_texture_st.zw + u_texture_st.xy * uv;
    if (textureLod(u_texture_map, fold_mirror(st, u_texture_mirror), 0.0).a < u_alpha_cutoff) discard;
}
#endif

#ifdef USE_BLEND
uniform float u_opacity;

// α of the fragment (under BLEND_TEXTURE, at its texture coordinate: the screen-space derivatives of
// its lookup pick the level).
float blend_alpha() {
#ifdef BLEND_TEXTURE
    vec2 st = u_texture_st.zw + u_texture_st.xy * v_uv;
    return u_opacity * textureGrad(u_texture_map, fold_mirror(st, u_texture_mirror), dFdx(st), dFdy(st)).a;
#else
    return u_opacity;
#endif
}
#endif
