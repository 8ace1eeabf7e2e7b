// Addressing of texture images shared by colour textures, bump and emission maps.
#if (defined(TEXTURE_IMAGE) && defined(SHADER_STAGE_FRAGMENT)) || defined(BUMP_IMAGE) || defined(BUMP_NORMAL) || \
    defined(EMISSION_MAP_IMAGE) || ((defined(USE_ALPHA_CUTOFF) || defined(BLEND_TEXTURE)) && defined(SHADER_STAGE_FRAGMENT))
// wrap = "mirror": s' = 1 − |(s mod 2) − 1| per coordinate where `mirror` is 1,
// then read with clamp-to-edge addressing (so s' = 1 reads the last texel).
// repeat and clamp are the sampler's GL_REPEAT and GL_CLAMP_TO_EDGE.
vec2 fold_mirror(vec2 st, vec2 mirror) {
    vec2 folded = 1.0 - abs(mod(st, 2.0) - 1.0);
    return vec2(mirror.x > 0.5 ? folded.x : st.x, mirror.y > 0.5 ? folded.y : st.y);
}
#endif
