#if NUM_LIGHT_SHADOWS > 0 && defined(SHADOW_TECHNIQUE_MAP) && defined(SHADOW_OFFSET_NORMAL)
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
