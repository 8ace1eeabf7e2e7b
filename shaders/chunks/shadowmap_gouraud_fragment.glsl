#if defined(SHADING_GOURAUD) && NUM_LIGHTS > 0 && NUM_LIGHT_SHADOWS > 0
    // The shadowed lights' per-vertex terms, each scaled by its per-pixel visibility.
    for (int k = 0; k < NUM_LIGHT_SHADOWS; ++k) {
        vec2 t = gl_FrontFacing ? v_shadowed_terms[k].xy : v_shadowed_terms[k].zw;
        float vis = shadow_visibility(k, v_position);
        direct.diffuse += min(u_shadow_light_diffuse[k] * (t.x * vis), vec3(BIG));
        direct.specular += min(u_shadow_light_specular[k] * (t.y * vis), vec3(BIG));
    }
#endif
