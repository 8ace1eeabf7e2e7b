#if defined(SHADING_GOURAUD) && NUM_LIGHTS > 0
    {
        vec3 n, V;
        gouraud_frame(n, V);
        DirectTerms front = direct_lighting(v_position, n, V, v_position);
        DirectTerms back = direct_lighting(v_position, -n, V, v_position);
        v_diffuse_front = front.diffuse;
        v_specular_front = front.specular;
        v_diffuse_back = back.diffuse;
        v_specular_back = back.specular;
    }
#endif
