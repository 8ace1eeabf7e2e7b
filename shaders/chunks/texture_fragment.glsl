    // The texture is sampled per pixel in every shading mode.
#if defined(USE_TEXTURE) || defined(LAYER_UV)
    vec2 lookup_st = u_texture_st.zw + u_texture_st.xy * v_uv;
#endif
#ifdef USE_TEXTURE
    vec3 texture_color = texture_value(lookup_st, dFdx(lookup_st), dFdy(lookup_st));
#endif
