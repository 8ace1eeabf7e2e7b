    vec4 world = u_model * vec4(a_position, 1.0);
    v_position = world.xyz;
    gl_Position = u_view_proj * world;
#ifdef SHADING_FLAT
    v_face_normal = u_normal_matrix * a_face_normal;
    v_face_position = (u_model * vec4(a_centroid, 1.0)).xyz;
#else
    v_normal = u_normal_matrix * a_normal;
#endif
