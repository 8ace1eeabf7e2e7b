// Shadow maps: the light-clip position per vertex (shadowmap_vertex).
#include <shadow_count>
#ifdef SHADOW_CLIP_PER_VERTEX
// Camera-relative world → light clip, as the fragment stage declares it.
uniform mat4 u_shadow_matrix[NUM_LIGHT_SHADOWS];
// Light-clip position M·(P, 1) of the vertex per directional/spot shadowed light (matrix index j).
out vec4 v_shadow_clip[NUM_MATRIX_LIGHT_SHADOWS];
#endif
