    // The texture is sampled per pixel in every shading mode.
#if defined(USE_TEXTURE) || defined(LAYER_UV)
    vec2 lookup_st = u_texture_st.zw + u_texture_st.xy * v_uv;
#endif
#ifdef USE_TEXTURE
    vec3 texture_color = texture_value(lookup_st, dFdx(lookup_st), dFdy(lookup_st));
#endif
#ifdef USE_EMISSION_MAP
    vec2 emission_st = u_emission_st.zw + u_emission_st.xy * v_uv;
    vec3 emission_term = min(u_emission_k * emission_value(emission_st, dFdx(emission_st), dFdy(emission_st)),
                             vec3(BIG));
#endif
