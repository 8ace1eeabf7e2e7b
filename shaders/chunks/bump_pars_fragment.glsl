#if defined(USE_BUMP) && !defined(SHADING_GOURAUD)
#ifdef SHADING_FLAT
flat in vec3 v_face_tangent_u;
flat in vec3 v_face_tangent_v;
flat in vec2 v_face_uv;
#else
in vec3 v_tangent_u;
in vec3 v_tangent_v;
#endif
#endif
