#if defined(SHADING_GOURAUD) && NUM_LIGHTS > 0
    {
        vec3 n = safe_normalize(v_normal, vec3(0.0, 1.0, 0.0));
#ifdef PROJECTION_ORTHOGRAPHIC
        vec3 V = -u_view_forward;
#else
        vec3 V = safe_normalize(-v_position, n);
#endif
        DirectTerms front = direct_lighting(v_position, n, V, v_position);
        DirectTerms back = direct_lighting(v_position, -n, V, v_position);
        v_diffuse_front = front.diffuse;
        v_specular_front = front.specular;
        v_diffuse_back = back.diffuse;
        v_specular_back = back.specular;
#ifdef GOURAUD_SHADOWED_LIGHTS
        for (int k = 0; k < NUM_LIGHT_SHADOWS; ++k)
            v_shadowed_terms[k] = vec4(front.shadowed[k], back.shadowed[k]);
#endif
    }
#endif
