// Cut-outs (a texture's alpha_cutoff): the surface is absent where the colour image's alpha, read at
// its full resolution with the texture's own addressing and filter, is below the cutoff. The same test
// runs in the main pass, the depth pass and the planar masks, so a hole lets light through where it
// shows the background (the reference decides it at level 0 too).
#ifdef USE_ALPHA_CUTOFF
#if !(defined(USE_TEXTURE) && defined(TEXTURE_IMAGE))
uniform sampler2D u_texture_map;
uniform vec2 u_texture_mirror;
#endif
#if !(defined(USE_TEXTURE) || defined(LAYER_UV))
uniform vec4 u_texture_st;
#endif
uniform float u_alpha_cutoff;

void alpha_cutoff_test(vec2 uv) {
    vec2 st = u_texture_st.zw + u_texture_st.xy * uv;
    if (textureLod(u_texture_map, fold_mirror(st, u_texture_mirror), 0.0).a < u_alpha_cutoff) discard;
}
#endif
