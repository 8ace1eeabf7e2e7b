    vec4 caster_world = u_model * vec4(a_position, 1.0);
    gl_Position = u_caster_view_proj * caster_world;
#ifdef USE_ALPHA_CUTOFF
    v_uv = a_uv;
#endif
#ifdef USE_PLANAR_PROJECTION
    // Linear in the unprojected point, so perspective-correct interpolation over the
    // projected triangle yields the distance of the point it came from.
    v_plane_distance = dot(u_plane.xyz, caster_world.xyz) + u_plane.w;
#endif
