#if defined(USE_BUMP) && !defined(SHADING_GOURAUD)
    {
        // The perturbation acts on m, the normal before the two-sided flip; the flip applies to m'.
        float bump_side = gl_FrontFacing ? 1.0 : -1.0;
#ifdef SHADING_FLAT
        // Flat: once per triangle, at its centroid's uv with its own tangents (mip level 0).
        N = bump_side * bump_normal(bump_side * N, v_face_tangent_u, v_face_tangent_v, v_face_uv,
                                    vec2(0.0), vec2(0.0));
#else
        vec2 bump_st = u_bump_st.zw + u_bump_st.xy * v_uv;
        N = bump_side * bump_normal(bump_side * N, v_tangent_u, v_tangent_v, v_uv, dFdx(bump_st), dFdy(bump_st));
#endif
    }
#endif
