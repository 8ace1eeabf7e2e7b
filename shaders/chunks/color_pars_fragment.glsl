#ifdef USE_VERTEX_COLOR
#ifdef SHADING_FLAT
flat in vec3 v_color;
#else
in vec3 v_color;
#endif
#endif
