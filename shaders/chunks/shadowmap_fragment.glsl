#if NUM_LIGHT_SHADOWS > 0
    shadow_normal = facing_normal;
#endif
