    // NaN never reaches a pixel: max(NaN, 0) is not guaranteed to be 0, so test explicitly.
    color = mix(color, vec3(0.0), vec3(isnan(color)));
    color = clamp(color, 0.0, 1.0);
#ifdef ENCODING_SRGB
    color = srgb_encode(color);
#endif
#ifdef USE_BLEND
    frag_color = vec4(color, clamp(blend_alpha(), 0.0, 1.0));
#else
    frag_color = vec4(color, 1.0);
#endif
