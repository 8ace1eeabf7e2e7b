// The direct terms of the lighting equation for all lights of the scene:
// Σ f_att·f_spot·vis·I_d·max(N·L, 0) and Σ f_att·f_spot·vis·I_s·spec, before the
// material coefficients (k_d, k_s are applied once, in layer_fragment). One loop
// over the lights, each with its shadow index k (shadow_count) and its visibility.
#include <shadow_count>
struct DirectTerms {
    vec3 diffuse;
    vec3 specular;
#if defined(GOURAUD_SHADOWED_LIGHTS) && defined(SHADER_STAGE_VERTEX)
    // Per vertex there is no visibility: shadowed light k is kept apart as the factors of its
    // I_d (x) and I_s (y), f_att·f_spot·max(N·L, 0) and f_att·f_spot·spec, for the fragment
    // stage to weigh with the per-pixel visibility (lights_fragment).
    vec2 shadowed[NUM_LIGHT_SHADOWS];
#endif
};

#ifdef LIGHTING_IN_THIS_STAGE

// Visibility of shadowed light k (−1: unshadowed, 1) at the pixel's surface point P; the
// vertex stage has none (its shadowed lights are kept apart instead).
float light_visibility(int k, vec3 P) {
#if NUM_LIGHT_SHADOWS > 0 && defined(SHADER_STAGE_FRAGMENT)
    if (k >= 0) return shadow_visibility(k, P);
#endif
    return 1.0;
}

// One light's lobes: x = N·L, y = the specular lobe; false past the specular cut (no
// term at all where N·L ≤ 0) or where the light is scaled to nothing.
bool light_lobes(vec3 L, vec3 N, vec3 V, float scale, out vec2 lobes) {
    lobes = vec2(0.0);
    float ndl = dot(N, L);
    if (!(ndl > 0.0) || !(scale > 0.0)) return false;
#ifdef USE_DIFFUSE
    lobes.x = ndl;
#endif
#ifdef USE_SPECULAR
#ifdef LIGHTING_BLINN_PHONG
    vec3 H = safe_normalize(L + V, N);
    float c = dot(N, H);
#else
    vec3 R = 2.0 * ndl * N - L;
    float c = dot(R, V);
#endif
    lobes.y = safe_pow(clamp(c, 0.0, 1.0), u_shininess);
#endif
    return true;
}

// Light k (−1: unshadowed) of colours Id, Is scaled by f_att·f_spot·vis into the terms.
void add_light(inout DirectTerms t, int k, vec3 L, vec3 N, vec3 V, vec3 Id, vec3 Is, float scale) {
    vec2 lobes;
    bool lit = light_lobes(L, N, V, scale, lobes);
#if defined(GOURAUD_SHADOWED_LIGHTS) && defined(SHADER_STAGE_VERTEX)
    if (k >= 0) {
        t.shadowed[k] = lit ? scale * lobes : vec2(0.0);
        return;
    }
#endif
    if (!lit) return;
#ifdef USE_DIFFUSE
    t.diffuse += min(Id * scale, vec3(BIG)) * lobes.x;
#endif
#ifdef USE_SPECULAR
    t.specular += min(Is * scale, vec3(BIG)) * lobes.y;
#endif
}

// 1 / (c + l·d + q·d²), bounded so that a light touching the surface
// saturates instead of overflowing (the limit value of the equation).
float attenuation(vec3 clq, float d) {
    float denom = clq.x + clq.y * d + clq.z * d * d;
    return 1.0 / max(denom, 1e-20);
}

DirectTerms direct_lighting(vec3 P, vec3 N, vec3 V, vec3 shadow_pos) {
    DirectTerms t;
    t.diffuse = vec3(0.0);
    t.specular = vec3(0.0);
#if defined(GOURAUD_SHADOWED_LIGHTS) && defined(SHADER_STAGE_VERTEX)
    for (int k = 0; k < NUM_LIGHT_SHADOWS; ++k) t.shadowed[k] = vec2(0.0);
#endif
#if NUM_DIR_LIGHTS > 0
    for (int i = 0; i < NUM_DIR_LIGHTS; ++i) {
        int k = SHADOW_INDEX(DIR, i);
        float vis = light_visibility(k, shadow_pos);
        add_light(t, k, dir_lights[i].to_light.xyz, N, V, dir_lights[i].diffuse.rgb,
                  dir_lights[i].specular.rgb, vis);
    }
#endif
#if NUM_POINT_LIGHTS > 0
    for (int i = 0; i < NUM_POINT_LIGHTS; ++i) {
        vec3 to_light = point_lights[i].position.xyz - P;
        float d = length(to_light);
        // A light exactly at P: take L = N, the limit that saturates.
        vec3 L = safe_normalize(to_light, N);
        int k = SHADOW_INDEX(POINT, i);
        float vis = light_visibility(k, shadow_pos);
        add_light(t, k, L, N, V, point_lights[i].diffuse.rgb, point_lights[i].specular.rgb,
                  vis * attenuation(point_lights[i].attenuation.xyz, d));
    }
#endif
#if NUM_SPOT_LIGHTS > 0
    for (int i = 0; i < NUM_SPOT_LIGHTS; ++i) {
        vec3 to_light = spot_lights[i].position.xyz - P;
        float d = length(to_light);
        vec3 L = safe_normalize(to_light, N);
        // The cone is compared in 1 − cos β = |D + L|²/2 (D and −L unit), which keeps its
        // precision near the axis where cos β itself rounds to 1 (a cutoff of 10⁻³°).
        vec3 dl = spot_lights[i].direction.xyz + L;
        float one_minus_cos = d > 0.0 ? 0.5 * dot(dl, dl) : 0.0;
        vec4 cone = spot_lights[i].cone;
        float f_spot = 0.0;
        if (one_minus_cos <= cone.x) {
            f_spot = pow_one_minus(one_minus_cos, spot_lights[i].direction.w);
            // smoothstep(cos(cutoff), cos(inner), cos β), in the same 1 − cos form.
            if (cone.z > 0.0) f_spot *= safe_smoothstep(-cone.x, -cone.y, -one_minus_cos);
        }
        int k = SHADOW_INDEX(SPOT, i);
        float vis = light_visibility(k, shadow_pos);
        add_light(t, k, L, N, V, spot_lights[i].diffuse.rgb, spot_lights[i].specular.rgb,
                  vis * f_spot * attenuation(spot_lights[i].attenuation.xyz, d));
    }
#endif
    return t;
}
#endif
