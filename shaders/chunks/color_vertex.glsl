#ifdef USE_VERTEX_COLOR
#ifdef SHADING_FLAT
    v_color = a_face_color;
#else
    v_color = a_color;
#endif
#endif
