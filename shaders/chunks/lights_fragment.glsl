    DirectTerms direct = DirectTerms(vec3(0.0), vec3(0.0));
#if NUM_LIGHTS > 0
#ifdef SHADING_GOURAUD
    direct.diffuse = gl_FrontFacing ? v_diffuse_front : v_diffuse_back;
    direct.specular = gl_FrontFacing ? v_specular_front : v_specular_back;
#ifdef GOURAUD_SHADOWED_LIGHTS
    // The shadowed lights' per-vertex factors, each with its colours and per-pixel visibility.
    for (int k = 0; k < NUM_LIGHT_SHADOWS; ++k) {
        vec2 f = gl_FrontFacing ? v_shadowed_terms[k].xy : v_shadowed_terms[k].zw;
        float vis = shadow_visibility(k, v_position);
        vec3 Id, Is;
        shadowed_light_colours(k, Id, Is);
        direct.diffuse += min(Id * (f.x * vis), vec3(BIG));
        direct.specular += min(Is * (f.y * vis), vec3(BIG));
    }
#endif
#else
    direct = direct_lighting(shade_position, N, V, v_position);
#endif
#endif
