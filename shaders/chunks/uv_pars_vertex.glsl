#ifdef USE_UV
in vec2 a_uv;
out vec2 v_uv;
#endif
