// Per-light, per-pixel shadow visibility vis_k ∈ [0, 1] of the shadowed lights:
// shadow buffers (SHADOW_TECHNIQUE_MAP) or the planar screen-space masks
// (SHADOW_TECHNIQUE_PLANAR), as shadow_visibility(k, P) for lighting_pars and lights_fragment.
#include <shadow_count>
#if NUM_LIGHT_SHADOWS > 0
// xyz: camera-relative light position (w = 1) or unit vector towards the light (w = 0).
uniform vec4 u_shadow_light[NUM_LIGHT_SHADOWS];
// The geometric normal facing the viewer, set by shadowmap_fragment.
vec3 shadow_normal = vec3(0.0, 1.0, 0.0);

#ifdef SHADOW_TECHNIQUE_MAP
uniform sampler2DShadow u_shadow_map[NUM_LIGHT_SHADOWS];
// Camera-relative world → light clip (directional and spot lights).
uniform mat4 u_shadow_matrix[NUM_LIGHT_SHADOWS];
// x: texel world size per unit of clip w (point: of face depth); y: normal offset in texels;
// z: explicit bias in scene units (< 0: automatic); w: 1 / texels per face side.
uniform vec4 u_shadow_params[NUM_LIGHT_SHADOWS];
uniform vec2 u_shadow_depth_range[NUM_LIGHT_SHADOWS];   // point lights: near, far
// Unit depth axis of a directional or spot buffer (the clip-w row of its matrix; for
// orthographic buffers, the direction towards the light), computed on the host.
uniform vec3 u_shadow_axis[NUM_LIGHT_SHADOWS];
#ifdef SHADOW_CLIP_PER_VERTEX
in vec4 v_shadow_clip[NUM_MATRIX_LIGHT_SHADOWS];   // M·(P, 1), map index j (shadowmap_vertex)
#endif
#ifdef SHADOW_FILTER_PCF
uniform float u_pcf_radius;                           // in texels
#endif

// Point lights: a 3 × 2 atlas of 90° faces (forward, up), face f at tile (f % 3, f / 3); the
// tables are renderer/shadows/buffers.py CUBE_FACES, defined by the composer (SPEC_DEFINES).
const vec3 CUBE_FORWARD[6] = vec3[6](CUBE_FORWARD_TABLE);
const vec3 CUBE_UP[6] = vec3[6](CUBE_UP_TABLE);

int cube_face(vec3 d) {
    vec3 a = abs(d);
    if (a.x >= a.y && a.x >= a.z) return d.x >= 0.0 ? 0 : 1;
    if (a.y >= a.z) return d.y >= 0.0 ? 2 : 3;
    return d.z >= 0.0 ? 4 : 5;
}

// One depth comparison of receiver direction d (from the light) sampled along direction s.
float cube_compare(int k, vec3 d, vec3 s) {
    int face = cube_face(s);
    vec3 fw = CUBE_FORWARD[face];
    vec3 up = CUBE_UP[face];
    float m = dot(s, fw);
    vec2 xy = vec2(dot(s, cross(fw, up)), dot(s, up)) / m;
    float inset = 0.5 * u_shadow_params[k].w;
    vec2 uv = (vec2(face % 3, face / 3) + clamp(0.5 + 0.5 * xy, inset, 1.0 - inset)) / vec2(3.0, 2.0);
    vec2 nf = u_shadow_depth_range[k];
    float depth = max(dot(d, fw), 1e-30);
    if (depth < nf.x) return 1.0;                // nearer than every caster
    float ref = nf.y / (nf.y - nf.x) * (1.0 - nf.x / depth);
    return texture(u_shadow_map[k], vec3(uv, ref));
}

float map_compare(int k, vec4 clip) {
    vec3 ndc = clip.xyz / clip.w;
    if (!(clip.w > 0.0) || any(greaterThan(abs(ndc), vec3(1.0)))) return 1.0;   // outside the buffer: unshadowed
    return texture(u_shadow_map[k], vec3(0.5 * ndc + 0.5));
}

#ifdef SHADOW_OFFSET_NORMAL
// Normal offset of (texels) · texel world size · sin θ, on the light's side of the surface.
// θ is the larger of the angles between the normal and the ray to the light L and between
// the normal and the buffer's depth axis (they differ off-axis in a perspective buffer).
vec3 normal_offset(vec3 L, vec3 axis, float texel) {
    float ndl = dot(shadow_normal, L);
    float nda = dot(shadow_normal, axis);
    float sin_theta = sqrt(max(1.0 - min(ndl * ndl, nda * nda), 0.0));
    return (ndl < 0.0 ? -shadow_normal : shadow_normal) * (texel * sin_theta);
}
#endif

// Light-clip position M·(P, 1) of the pixel's surface point for matrix light k.
vec4 shadow_light_clip(int k, vec3 P) {
#ifdef SHADOW_CLIP_PER_VERTEX
    return v_shadow_clip[SHADOW_MATRIX_INDEX(k)];
#else
    return u_shadow_matrix[k] * vec4(P, 1.0);
#endif
}

// P: the pixel's camera-relative surface point (v_position, which v_shadow_clip follows).
float shadow_visibility(int k, vec3 P) {
    vec4 light = u_shadow_light[k];
    vec4 prm = u_shadow_params[k];
    // A directional light's xyz is already the unit vector towards the light (w = 0).
    vec3 L = SHADOW_IS(DIR, k) ? light.xyz : safe_normalize(light.xyz - P, shadow_normal);
    if (SHADOW_IS(POINT, k)) {
        vec3 r = P - light.xyz;
#if defined(SHADOW_OFFSET_NORMAL)
        vec3 d = r + normal_offset(L, CUBE_FORWARD[cube_face(r)], prm.x * prm.y * max3(abs(r)));
#elif defined(SHADOW_OFFSET_EXPLICIT)
        vec3 d = r + prm.z * L;
#else
        vec3 d = r;
#endif
#ifdef SHADOW_FILTER_PCF
        // Taps spread across the face (and over its edges) in direction space.
        int face = cube_face(d);
        vec3 fw = CUBE_FORWARD[face], up = CUBE_UP[face];
        float step_dir = 2.0 * prm.w * dot(d, fw);        // one texel in direction units
        int n = clamp(int(ceil(u_pcf_radius)), 1, 4);
        float h = u_pcf_radius / float(n) * step_dir;
        float sum = 0.0;
        for (int y = -n; y <= n; ++y)
            for (int x = -n; x <= n; ++x)
                sum += cube_compare(k, d, d + (float(x) * h) * cross(fw, up) + (float(y) * h) * up);
        return sum / float((2 * n + 1) * (2 * n + 1));
#else
        return cube_compare(k, d, d);
#endif
    }
    // clip(P + offset) = M·(P, 1) + M·(offset, 0): the affine part comes interpolated. No
    // offset at all on a surface no buffer holds under the automatic bias: it cannot
    // shadow itself (renderer/shadows/participants.py, `shadow_features`).
    vec4 clip = shadow_light_clip(k, P);
#if defined(SHADOW_OFFSET_NORMAL)
    clip += u_shadow_matrix[k] * vec4(normal_offset(L, u_shadow_axis[k], prm.x * prm.y * clip.w), 0.0);
#elif defined(SHADOW_OFFSET_EXPLICIT)
    clip += u_shadow_matrix[k] * vec4(prm.z * L, 0.0);
#endif
#ifdef SHADOW_FILTER_PCF
    int n = clamp(int(ceil(u_pcf_radius)), 1, 4);
    // One texel in clip units: 2 / size, times w for a perspective buffer.
    float h = u_pcf_radius / float(n) * 2.0 * prm.w * clip.w;
    float sum = 0.0;
    for (int y = -n; y <= n; ++y)
        for (int x = -n; x <= n; ++x)
            sum += map_compare(k, clip + vec4(float(x) * h, float(y) * h, 0.0, 0.0));
    return sum / float((2 * n + 1) * (2 * n + 1));
#else
    return map_compare(k, clip);
#endif
}
#endif

#ifdef SHADOW_TECHNIQUE_PLANAR
// One RGBA8 screen-space mask per four lights: channel k % 4 of mask k / 4 is 0 where
// light k's projected casters cover the plane.
uniform sampler2D u_planar_mask[(NUM_LIGHT_SHADOWS + 3) / 4];

float shadow_visibility(int k, vec3 P) {
    return texelFetch(u_planar_mask[k / 4], ivec2(gl_FragCoord.xy), 0)[k % 4];
}
#endif

// The shadow layer: the mean visibility of the shadowed lights.
float shadow_mean_visibility(vec3 P) {
    float sum = 0.0;
    for (int k = 0; k < NUM_LIGHT_SHADOWS; ++k) sum += shadow_visibility(k, P);
    return sum / float(NUM_LIGHT_SHADOWS);
}
#endif
