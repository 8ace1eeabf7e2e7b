#ifdef USE_BUMP
    // Tangents are position derivatives: they transform by the model matrix itself.
#if defined(SHADING_FLAT)
    v_face_tangent_u = mat3(u_model) * a_face_tangent_u;
    v_face_tangent_v = mat3(u_model) * a_face_tangent_v;
    v_face_uv = a_centroid_uv;
#elif defined(SHADING_GOURAUD)
    // Gouraud lights the vertices, so their normals are perturbed here, at each vertex's (s, t).
    if (max3(abs(v_normal)) > 0.0) {
        vec3 bump_m = safe_normalize(v_normal, vec3(0.0, 1.0, 0.0));
        vec3 bumped = bump_normal(bump_m, mat3(u_model) * a_tangent_u, mat3(u_model) * a_tangent_v, a_uv,
                                  vec2(0.0), vec2(0.0));
        if (bumped != bump_m) v_normal = bumped;
    }
#else
    v_tangent_u = mat3(u_model) * a_tangent_u;
    v_tangent_v = mat3(u_model) * a_tangent_v;
#endif
#endif
