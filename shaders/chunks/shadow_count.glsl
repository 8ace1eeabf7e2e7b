// The shadowed lights this program receives and their global shadow index k: the composer
// defines NUM_LIGHT_SHADOWS and SHADOW_BASE_<TYPE> from renderer/lights_block.py LIGHT_TYPES
// (directional, then point, then spot), and each type's shadowed lights are its first ones.
// This is the one place that maps k to a light and back.
#ifndef SHADOW_COUNT_GLSL
#define SHADOW_COUNT_GLSL
// k of light i of TYPE (DIR, POINT, SPOT), −1 when that light casts no shadow here.
#define SHADOW_INDEX(TYPE, i) ((i) < NUM_##TYPE##_LIGHT_SHADOWS ? SHADOW_BASE_##TYPE + (i) : -1)
// Whether k is a shadowed light of TYPE, and which of that type's lights it is.
#define SHADOW_IS(TYPE, k) ((k) >= SHADOW_BASE_##TYPE && (k) < SHADOW_BASE_##TYPE + NUM_##TYPE##_LIGHT_SHADOWS)
#define SHADOW_LIGHT(TYPE, k) ((k) - SHADOW_BASE_##TYPE)
// Directional and spot shadowed lights: one light-space matrix each, at matrix index
// j = SHADOW_MATRIX_INDEX(k) (directional, then spot lights).
#define NUM_MATRIX_LIGHT_SHADOWS (NUM_DIR_LIGHT_SHADOWS + NUM_SPOT_LIGHT_SHADOWS)
#define SHADOW_MATRIX_INDEX(k) (SHADOW_IS(DIR, k) ? (k) : (k) - NUM_POINT_LIGHT_SHADOWS)
// Up to this many matrix lights, the light-clip position M·(P, 1) of the surface point is
// computed per vertex and interpolated (exact: it is affine in P, like v_position); more
// would crowd out the other varyings, so they transform per pixel.
#define MAX_SHADOW_CLIP_VARYINGS 4
#if defined(SHADOW_TECHNIQUE_MAP) && NUM_MATRIX_LIGHT_SHADOWS > 0 && NUM_MATRIX_LIGHT_SHADOWS <= MAX_SHADOW_CLIP_VARYINGS
#define SHADOW_CLIP_PER_VERTEX
#endif
#endif
