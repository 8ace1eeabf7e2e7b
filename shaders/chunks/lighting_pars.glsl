// The direct terms of the lighting equation for all lights of the scene:
// Σ f_att·f_spot·I_d·max(N·L, 0) and Σ f_att·f_spot·I_s·spec, before the
// material coefficients (k_d, k_s are applied once, in layer_fragment).
struct DirectTerms {
    vec3 diffuse;
    vec3 specular;
};

#ifdef LIGHTING_IN_THIS_STAGE

// Per-light shadow visibility; a shadow chunk included earlier may define it.
#ifndef LIGHT_VISIBILITY
#define LIGHT_VISIBILITY(kind, i, shadow_pos) 1.0
#endif

void add_light(inout DirectTerms t, vec3 L, vec3 N, vec3 V, vec3 Id, vec3 Is, float scale) {
    float ndl = dot(N, L);
    // The specular cut: no term at all where N·L ≤ 0.
    if (!(ndl > 0.0) || !(scale > 0.0)) return;
#ifdef USE_DIFFUSE
    t.diffuse += min(Id * scale, vec3(BIG)) * ndl;
#endif
#ifdef USE_SPECULAR
#ifdef LIGHTING_BLINN_PHONG
    vec3 H = safe_normalize(L + V, N);
    float c = dot(N, H);
#else
    vec3 R = 2.0 * ndl * N - L;
    float c = dot(R, V);
#endif
    t.specular += min(Is * scale, vec3(BIG)) * safe_pow(clamp(c, 0.0, 1.0), u_shininess);
#endif
}

// 1 / (c + l·d + q·d²), bounded so that a light touching the surface
// saturates instead of overflowing (the limit value of the equation).
float attenuation(vec3 clq, float d) {
    float denom = clq.x + clq.y * d + clq.z * d * d;
    return 1.0 / max(denom, 1e-20);
}

DirectTerms direct_lighting(vec3 P, vec3 N, vec3 V, vec3 shadow_pos) {
    DirectTerms t = DirectTerms(vec3(0.0), vec3(0.0));
#if NUM_DIR_LIGHTS > 0
    for (int i = 0; i < NUM_DIR_LIGHTS; ++i) {
        float vis = LIGHT_VISIBILITY(DIR, i, shadow_pos);
        add_light(t, dir_lights[i].to_light.xyz, N, V, dir_lights[i].diffuse.rgb,
                  dir_lights[i].specular.rgb, vis);
    }
#endif
#if NUM_POINT_LIGHTS > 0
    for (int i = 0; i < NUM_POINT_LIGHTS; ++i) {
        vec3 to_light = point_lights[i].position.xyz - P;
        float d = length(to_light);
        // A light exactly at P: take L = N, the limit that saturates.
        vec3 L = safe_normalize(to_light, N);
        float vis = LIGHT_VISIBILITY(POINT, i, shadow_pos);
        add_light(t, L, N, V, point_lights[i].diffuse.rgb, point_lights[i].specular.rgb,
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
        float vis = LIGHT_VISIBILITY(SPOT, i, shadow_pos);
        add_light(t, L, N, V, spot_lights[i].diffuse.rgb, spot_lights[i].specular.rgb,
                  vis * f_spot * attenuation(spot_lights[i].attenuation.xyz, d));
    }
#endif
    return t;
}
#endif
