// Gouraud: the direct terms are evaluated per vertex, for both sides of the
// surface (two-sided lighting), and interpolated unclamped.
#if defined(SHADING_GOURAUD) && NUM_LIGHTS > 0
uniform vec3 u_view_forward;    // camera forward (orthographic V = −forward)
out vec3 v_diffuse_front;
out vec3 v_specular_front;
out vec3 v_diffuse_back;
out vec3 v_specular_back;
#endif
