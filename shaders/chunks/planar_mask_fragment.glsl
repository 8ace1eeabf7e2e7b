#ifdef USE_PLANAR_PROJECTION
    // A caster's part below (or in) the plane cannot shadow its lit side.
    if (!(v_plane_distance > 0.0)) discard;
    frag_mask = vec4(0.0);
#endif
