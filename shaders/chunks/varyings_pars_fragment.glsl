// What the vertex stage hands over, and the camera the fragment stage needs.
in vec3 v_position;
#ifdef SHADING_FLAT
flat in vec3 v_face_normal;
flat in vec3 v_face_position;
#else
in vec3 v_normal;
#endif
uniform vec3 u_view_forward;    // unit camera forward, world space
