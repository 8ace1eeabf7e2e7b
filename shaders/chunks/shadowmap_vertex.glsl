#ifdef SHADOW_CLIP_PER_VERTEX
    for (int k = 0; k < NUM_LIGHT_SHADOWS; ++k)
        if (!SHADOW_IS(POINT, k)) v_shadow_clip[SHADOW_MATRIX_INDEX(k)] = u_shadow_matrix[k] * world;
#endif
