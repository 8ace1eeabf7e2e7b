// A shadow-map lookup and its filter: one depth comparison (hard) or the PCF kernel's mean.
#if NUM_LIGHT_SHADOWS > 0 && defined(SHADOW_TECHNIQUE_MAP)
#ifdef SHADOW_FILTER_PCF
uniform float u_pcf_radius;                           // in texels
#endif

// Where light k's buffer is read: a point light's direction d (from the light; right, up: the
// axes of its cube face) or a directional/spot light's light-clip position. step: one texel
// in the lookup's units (2 / size, times clip w or d's depth along the face's forward).
struct ShadowLookup {
    bool cube;
    vec3 d;
    vec3 right;
    vec3 up;
    vec4 clip;
    float step;
};

float map_compare(int k, vec4 clip) {
    vec3 ndc = clip.xyz / clip.w;
    if (!(clip.w > 0.0) || any(greaterThan(abs(ndc), vec3(1.0)))) return 1.0;   // outside the buffer: unshadowed
    return texture(u_shadow_map[k], vec3(0.5 * ndc + 0.5));
}

// One depth comparison of the lookup moved by o (in its units): across the cube face (and over
// its edges) in direction space, or across the buffer in clip space.
float shadow_tap(int k, ShadowLookup s, vec2 o) {
#if NUM_POINT_LIGHT_SHADOWS > 0
    if (s.cube) return cube_compare(k, s.d, s.d + o.x * s.right + o.y * s.up);
#endif
    return map_compare(k, s.clip + vec4(o, 0.0, 0.0));
}

float shadow_filtered(int k, ShadowLookup s) {
#ifdef SHADOW_FILTER_PCF
    // (2n + 1)² taps, n = ⌈radius⌉ ≤ 4, spaced so that they span the radius.
    int n = clamp(int(ceil(u_pcf_radius)), 1, 4);
    float h = u_pcf_radius / float(n) * s.step;
    float sum = 0.0;
    for (int y = -n; y <= n; ++y)
        for (int x = -n; x <= n; ++x)
            sum += shadow_tap(k, s, vec2(float(x) * h, float(y) * h));
    return sum / float((2 * n + 1) * (2 * n + 1));
#else
    return shadow_tap(k, s, vec2(0.0));
#endif
}
#endif
