// Per-pixel visibility vis_k ∈ [0, 1] of shadowed light k from its shadow map, as
// shadow_visibility(k, P) for lighting_pars, lights_fragment and the shadow layer.
#if NUM_LIGHT_SHADOWS > 0 && defined(SHADOW_TECHNIQUE_MAP)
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
#if NUM_POINT_LIGHT_SHADOWS > 0
    if (SHADOW_IS(POINT, k)) {
        vec3 r = P - light.xyz;
#if defined(SHADOW_OFFSET_NORMAL)
        vec3 d = r + normal_offset(L, CUBE_FORWARD[cube_face(r)], prm.x * prm.y * max3(abs(r)));
#elif defined(SHADOW_OFFSET_EXPLICIT)
        vec3 d = r + prm.z * L;
#else
        vec3 d = r;
#endif
        int face = cube_face(d);
        vec3 fw = CUBE_FORWARD[face], up = CUBE_UP[face];
        return shadow_filtered(k, ShadowLookup(true, d, cross(fw, up), up, vec4(0.0), 2.0 * prm.w * dot(d, fw)));
    }
#endif
    // clip(P + offset) = M·(P, 1) + M·(offset, 0): the affine part comes interpolated. No
    // offset at all on a surface no buffer holds under the automatic bias: it cannot
    // shadow itself (renderer/shadows/participants.py, `shadow_features`).
    vec4 clip = shadow_light_clip(k, P);
#if defined(SHADOW_OFFSET_NORMAL)
    clip += u_shadow_matrix[k] * vec4(normal_offset(L, u_shadow_axis[k], prm.x * prm.y * clip.w), 0.0);
#elif defined(SHADOW_OFFSET_EXPLICIT)
    clip += u_shadow_matrix[k] * vec4(prm.z * L, 0.0);
#endif
    return shadow_filtered(k, ShadowLookup(false, vec3(0.0), vec3(0.0), vec3(0.0), clip, 2.0 * prm.w * clip.w));
}
#endif
