#if NUM_LIGHT_SHADOWS > 0 && defined(SHADOW_TECHNIQUE_MAP)
    shadow_normal = facing_normal;
#endif
