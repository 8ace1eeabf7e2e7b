// The number of shadowed lights this program receives (global shadow index k:
// directional, then point, then spot shadowed lights).
#ifndef NUM_LIGHT_SHADOWS
#define NUM_LIGHT_SHADOWS (NUM_DIR_LIGHT_SHADOWS + NUM_POINT_LIGHT_SHADOWS + NUM_SPOT_LIGHT_SHADOWS)
// Directional and spot shadowed lights: one light-space matrix each (map index j =
// k for directional, k − NUM_POINT_LIGHT_SHADOWS for spot lights).
#define NUM_MATRIX_LIGHT_SHADOWS (NUM_DIR_LIGHT_SHADOWS + NUM_SPOT_LIGHT_SHADOWS)
// Up to this many matrix lights, the light-clip position M·(P, 1) of the surface point is
// computed per vertex and interpolated (exact: it is affine in P, like v_position); more
// would crowd out the other varyings, so they transform per pixel.
#define MAX_SHADOW_CLIP_VARYINGS 4
#if defined(SHADOW_TECHNIQUE_MAP) && NUM_MATRIX_LIGHT_SHADOWS > 0 && NUM_MATRIX_LIGHT_SHADOWS <= MAX_SHADOW_CLIP_VARYINGS
#define SHADOW_CLIP_PER_VERTEX
#endif
#endif
