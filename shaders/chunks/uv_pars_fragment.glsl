#ifdef USE_UV
in vec2 v_uv;
#endif
