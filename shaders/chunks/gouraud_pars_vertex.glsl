// Gouraud: the direct terms are evaluated per vertex, for both sides of the
// surface (two-sided lighting), and interpolated unclamped.
#if defined(SHADING_GOURAUD) && NUM_LIGHTS > 0
uniform vec3 u_view_forward;    // camera forward (orthographic V = −forward)
out vec3 v_diffuse_front;
out vec3 v_specular_front;
out vec3 v_diffuse_back;
out vec3 v_specular_back;
#ifdef GOURAUD_SHADOWED_LIGHTS
// Shadowed light k's factors of its colours (DirectTerms.shadowed): xy front, zw back.
out vec4 v_shadowed_terms[NUM_LIGHT_SHADOWS];
#endif
#endif
