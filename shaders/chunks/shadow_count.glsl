// The number of shadowed lights this program receives (global shadow index k:
// directional, then point, then spot shadowed lights).
#ifndef NUM_LIGHT_SHADOWS
#define NUM_LIGHT_SHADOWS (NUM_DIR_LIGHT_SHADOWS + NUM_POINT_LIGHT_SHADOWS + NUM_SPOT_LIGHT_SHADOWS)
#endif
