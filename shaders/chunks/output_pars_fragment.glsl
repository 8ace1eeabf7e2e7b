#ifdef LAYER_DEPTH
uniform vec2 u_depth_range;     // near, far of the camera
#endif
#ifdef ENCODING_SRGB
// The exact IEC 61966-2-1 encoding of a linear value in [0, 1].
vec3 srgb_encode(vec3 c) {
    vec3 lo = 12.92 * c;
    vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
    return mix(hi, lo, vec3(lessThanEqual(c, vec3(0.0031308))));
}
#endif
