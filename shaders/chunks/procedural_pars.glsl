// Procedural textures: analytic functions of the lookup point (s, t),
// evaluated per pixel (per vertex for gouraud heights), never baked.
// `wrap` does not apply to them. Definitions in the README.
#if defined(BUMP_CHECKER) || ((defined(TEXTURE_CHECKER) || defined(EMISSION_MAP_CHECKER)) && defined(SHADER_STAGE_FRAGMENT))
// colors[0] where ⌊s·scale⌋ + ⌊t·scale⌋ is even.
vec3 procedural_checker(vec2 st, float scale, vec3 c0, vec3 c1) {
    vec2 cell = floor(st * scale);
    return mod(cell.x + cell.y, 2.0) < 0.5 ? c0 : c1;
}
#endif

#if defined(BUMP_STRIPES) || ((defined(TEXTURE_STRIPES) || defined(EMISSION_MAP_STRIPES)) && defined(SHADER_STAGE_FRAGMENT))
// colors[0] where ⌊s·scale⌋ is even.
vec3 procedural_stripes(vec2 st, float scale, vec3 c0, vec3 c1) {
    return mod(floor(st.x * scale), 2.0) < 0.5 ? c0 : c1;
}
#endif

#if defined(BUMP_FAKE_SPHERE) || ((defined(TEXTURE_FAKE_SPHERE) || defined(EMISSION_MAP_FAKE_SPHERE)) && defined(SHADER_STAGE_FRAGMENT))
// The lecture's fake sphere: grey 1 − r/0.3 inside r = |(s, t) − (0.5, 0.5)| < 0.3, else 0.2.
vec3 procedural_fake_sphere(vec2 st) {
    float r = length(st - vec2(0.5));
    return vec3(r < 0.3 ? 1.0 - r / 0.3 : 0.2);
}
#endif

#if defined(BUMP_NOISE) || ((defined(TEXTURE_NOISE) || defined(EMISSION_MAP_NOISE)) && defined(SHADER_STAGE_FRAGMENT))
// Lattice value n(i, j) = hash(i, j, seed) / 2²⁴ (uint arithmetic wraps mod 2³²).
float noise_lattice(int i, int j, uint seed) {
    uint h = (uint(i) * 0x8da6b343u) ^ (uint(j) * 0xd8163841u) ^ (seed * 0xcb1ab31fu);
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    return float(h >> 8) / 16777216.0;
}

float noise_fade(float t) { return t * t * (3.0 - 2.0 * t); }

// Value noise: bilinear blend of the four lattice values with weights w(fx), w(fy),
// w(t) = t²(3 − 2t); colour = colors[1] + value·(colors[0] − colors[1]).
vec3 procedural_noise(vec2 st, float scale, vec3 c0, vec3 c1, int seed) {
    vec2 x = st * scale;
    vec2 cell = floor(x);
    vec2 f = x - cell;
    // 32-bit signed lattice indices; they saturate where |x| reaches 2³¹.
    ivec2 i = ivec2(clamp(cell, vec2(-2147483648.0), vec2(2147483520.0)));
    uint sd = uint(seed);
    float n00 = noise_lattice(i.x, i.y, sd);
    float n10 = noise_lattice(i.x + 1, i.y, sd);
    float n01 = noise_lattice(i.x, i.y + 1, sd);
    float n11 = noise_lattice(i.x + 1, i.y + 1, sd);
    float wx = noise_fade(f.x);
    float wy = noise_fade(f.y);
    float value = mix(mix(n00, n10, wx), mix(n01, n11, wx), wy);
    return c1 + value * (c0 - c1);
}
#endif
