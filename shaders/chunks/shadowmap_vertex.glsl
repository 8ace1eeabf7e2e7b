#ifdef SHADOW_CLIP_PER_VERTEX
    for (int j = 0; j < NUM_MATRIX_LIGHT_SHADOWS; ++j)
        v_shadow_clip[j] = u_shadow_matrix[j < NUM_DIR_LIGHT_SHADOWS ? j : j + NUM_POINT_LIGHT_SHADOWS] * world;
#endif
