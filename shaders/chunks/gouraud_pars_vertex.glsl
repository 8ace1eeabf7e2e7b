// Gouraud: the direct terms are evaluated per vertex, for both sides of the
// surface (two-sided lighting), and interpolated unclamped.
#if defined(SHADING_GOURAUD) && NUM_LIGHTS > 0
uniform vec3 u_view_forward;    // camera forward (orthographic V = −forward)
out vec3 v_diffuse_front;
out vec3 v_specular_front;
out vec3 v_diffuse_back;
out vec3 v_specular_back;

// The unit normal and view vector a vertex is lit with (by gouraud_vertex and
// shadowmap_gouraud_vertex alike).
void gouraud_frame(out vec3 n, out vec3 V) {
    n = safe_normalize(v_normal, vec3(0.0, 1.0, 0.0));
#ifdef PROJECTION_ORTHOGRAPHIC
    V = -u_view_forward;
#else
    V = safe_normalize(-v_position, n);
#endif
}
#endif
