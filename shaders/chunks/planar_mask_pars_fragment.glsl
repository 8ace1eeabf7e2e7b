#ifdef USE_PLANAR_PROJECTION
in float v_plane_distance;
out vec4 frag_mask;
#endif
