#ifdef USE_UV
    v_uv = a_uv;
#endif
