#if NUM_LIGHT_SHADOWS > 0
// The shadow layer: the mean visibility of the shadowed lights.
float shadow_mean_visibility(vec3 P) {
    float sum = 0.0;
    for (int k = 0; k < NUM_LIGHT_SHADOWS; ++k) sum += shadow_visibility(k, P);
    return sum / float(NUM_LIGHT_SHADOWS);
}
#endif
