// Vertex colours (a mesh's per-vertex C): interpolated as the normal is, or one per
// triangle (the mean of its corners) under flat shading.
#ifdef USE_VERTEX_COLOR
#ifdef SHADING_FLAT
in vec3 a_face_color;
flat out vec3 v_color;
#else
in vec3 a_color;
out vec3 v_color;
#endif
#endif
