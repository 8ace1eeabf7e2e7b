    DirectTerms direct = DirectTerms(vec3(0.0), vec3(0.0));
#if NUM_LIGHTS > 0
#ifdef SHADING_GOURAUD
    direct.diffuse = gl_FrontFacing ? v_diffuse_front : v_diffuse_back;
    direct.specular = gl_FrontFacing ? v_specular_front : v_specular_back;
#else
    direct = direct_lighting(shade_position, N, V, v_position);
#endif
#endif
