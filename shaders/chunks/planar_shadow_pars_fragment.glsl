// Per-pixel visibility of shadowed light k from the planar screen-space masks, as
// shadow_visibility(k, P) (P unused: the masks are in screen space).
#if NUM_LIGHT_SHADOWS > 0 && defined(SHADOW_TECHNIQUE_PLANAR)
// One RGBA8 mask per four lights: channel k % 4 of mask k / 4 is 0 where light k's projected
// casters cover the plane.
uniform sampler2D u_planar_mask[(NUM_LIGHT_SHADOWS + 3) / 4];

float shadow_visibility(int k, vec3 P) {
    return texelFetch(u_planar_mask[k / 4], ivec2(gl_FragCoord.xy), 0)[k % 4];
}
#endif
