    // The geometric normal facing the viewer, from screen-space derivatives:
    // the fallback where an interpolated normal vanishes.
    vec3 facing_normal = safe_normalize(cross(dFdx(v_position), dFdy(v_position)), -u_view_forward);
#ifdef SHADING_FLAT
    vec3 shade_position = v_face_position;
    vec3 raw_normal = v_face_normal;
#else
    vec3 shade_position = v_position;
    vec3 raw_normal = v_normal;
#endif
    // Two-sided lighting: seen from its back, a surface's normal is negated.
    vec3 N = max3(abs(raw_normal)) > 0.0
        ? safe_normalize(raw_normal, facing_normal) * (gl_FrontFacing ? 1.0 : -1.0)
        : facing_normal;
#ifdef PROJECTION_ORTHOGRAPHIC
    vec3 V = -u_view_forward;
#else
    vec3 V = safe_normalize(-shade_position, N);
#endif
