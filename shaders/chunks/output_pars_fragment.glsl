#ifdef LAYER_DEPTH
uniform vec2 u_depth_range;     // near, far of the camera
#endif
#ifdef ENCODING_SRGB
// The exact IEC 61966-2-1 encoding of a linear value in [0, 1]; the SRGB_ numbers are
// renderer/encode.py's, defined by the composer (SPEC_DEFINES).
vec3 srgb_encode(vec3 c) {
    vec3 lo = SRGB_SLOPE * c;
    vec3 hi = SRGB_SCALE * pow(c, vec3(1.0 / SRGB_GAMMA)) - SRGB_OFFSET;
    return mix(hi, lo, vec3(lessThanEqual(c, vec3(SRGB_LINEAR_LIMIT))));
}
#endif
