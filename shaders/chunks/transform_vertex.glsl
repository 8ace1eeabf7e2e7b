    vec4 world = u_model * vec4(a_position, 1.0);
    v_position = world.xyz;
    gl_Position = u_view_proj * world;
#ifdef SHADING_FLAT
    v_face_normal = u_normal_matrix * a_face_normal;
    v_face_position = (u_model * vec4(a_centroid, 1.0)).xyz;
#else
    v_normal = u_normal_matrix * a_normal;
#endif
#ifdef USE_INSTANCED
    // The instance's material, for the fragment stage (material_pars).
    v_ambient_term = i_ambient_term;
#ifdef USE_DIFFUSE
    v_kd = i_kd;
#endif
#ifdef USE_SPECULAR
    v_ks = i_specular.xyz;
#if !defined(LIGHTING_IN_THIS_STAGE)
    v_shininess = i_specular.w;
#endif
#endif
#endif
