// Shadow maps: the light-clip position per vertex (shadowmap_vertex).
// Gouraud with shadows: the vertex stage evaluates the unshadowed lights into
// the usual varyings and each shadowed light separately, as two scalars per
// side (its diffuse and specular factors; the light's colours are constant),
// so that the fragment stage can apply per-pixel visibility to each.
#include <shadow_count>
#ifdef SHADOW_CLIP_PER_VERTEX
// Camera-relative world → light clip, as the fragment stage declares it.
uniform mat4 u_shadow_matrix[NUM_LIGHT_SHADOWS];
// Light-clip position M·(P, 1) of the vertex per directional/spot shadowed light (map index j).
out vec4 v_shadow_clip[NUM_MATRIX_LIGHT_SHADOWS];
#endif

#if defined(SHADING_GOURAUD) && NUM_LIGHTS > 0 && NUM_LIGHT_SHADOWS > 0
// −1: direct_lighting sums the unshadowed lights only; k: only shadowed light k.
int shadow_select = -1;

float shadow_selected(int k, bool shadowed) {
    if (shadowed) return k == shadow_select ? 1.0 : 0.0;
    return shadow_select < 0 ? 1.0 : 0.0;
}
float light_select_DIR(int i) { return shadow_selected(i, i < NUM_DIR_LIGHT_SHADOWS); }
float light_select_POINT(int i) { return shadow_selected(NUM_DIR_LIGHT_SHADOWS + i, i < NUM_POINT_LIGHT_SHADOWS); }
float light_select_SPOT(int i) {
    return shadow_selected(NUM_DIR_LIGHT_SHADOWS + NUM_POINT_LIGHT_SHADOWS + i, i < NUM_SPOT_LIGHT_SHADOWS);
}
#define LIGHT_VISIBILITY(kind, i, shadow_pos) light_select_##kind(i)

// x: front diffuse, y: front specular, z: back diffuse, w: back specular factor.
out vec4 v_shadowed_terms[NUM_LIGHT_SHADOWS];
#endif
