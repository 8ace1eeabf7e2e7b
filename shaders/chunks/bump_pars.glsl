// Bump mapping: Blinn's perturbation of the shading normal by a height field
// h(s, t) = strength · luminance(height source at (s, t)), or (BUMP_NORMAL) the
// normal read from a tangent-space normal map. It runs where the lighting's
// normal is: the vertex stage for gouraud, the fragment stage else.
#if defined(USE_BUMP) && ((defined(SHADING_GOURAUD) && defined(SHADER_STAGE_VERTEX)) || (!defined(SHADING_GOURAUD) && defined(SHADER_STAGE_FRAGMENT)))
#define BUMP_IN_THIS_STAGE
#endif

#ifdef BUMP_IN_THIS_STAGE
uniform vec4 u_bump_st;             // xy: repeat, zw: offset of the height source
uniform float u_bump_strength;
uniform vec2 u_bump_delta;          // central-difference steps (δs, δt)
#if defined(BUMP_IMAGE) || defined(BUMP_NORMAL)
uniform sampler2D u_bump_map;       // stored values / 255, never sRGB-decoded
uniform vec2 u_bump_mirror;
#else
uniform float u_bump_scale;
uniform vec3 u_bump_color0;
uniform vec3 u_bump_color1;
uniform int u_bump_seed;
#endif

#ifdef BUMP_NORMAL
// m' = normalize(n_s·T + n_t·B + n_z·m) for n = (2·rgb − 1) ⊙ (strength, strength, 1) read at the
// texture coordinate uv: T is P_s made orthogonal to m, B = ±(m × T) on P_t's side (the sign of
// (P_s × P_t)·m, as MikkTSpace's bitangent sign), for the unit normal m before the two-sided flip;
// Pu, Pv: world-space ∂P/∂u, ∂P/∂v (P_s = P_u / repeat_u: only its direction matters).
vec3 bump_normal(vec3 m, vec3 Pu, vec3 Pv, vec2 uv, vec2 dx, vec2 dy) {
    vec2 st = u_bump_st.zw + u_bump_st.xy * uv;
#ifdef SHADER_STAGE_VERTEX
    vec3 c = textureLod(u_bump_map, fold_mirror(st, u_bump_mirror), 0.0).rgb;
#else
    vec3 c = textureGrad(u_bump_map, fold_mirror(st, u_bump_mirror), dx, dy).rgb;
#endif
    vec3 n = (2.0 * c - 1.0) * vec3(u_bump_strength, u_bump_strength, 1.0);
    float sigma = max(max3(abs(Pu)), max3(abs(Pv)));
    if (!(sigma > 0.0)) return m;
    vec3 ps = Pu / sigma * sign(u_bump_st.x);
    vec3 pt = Pv / sigma * sign(u_bump_st.y);
    vec3 t = ps - m * dot(m, ps);
    float len_t = length(t);
    // No s direction on the surface (a zero repeat, degenerate uvs, P_s along m): unperturbed.
    if (!(len_t > 1e-6)) return m;
    t /= len_t;
    vec3 b = (dot(cross(ps, pt), m) < 0.0 ? -1.0 : 1.0) * cross(m, t);
    return safe_normalize(n.x * t + n.y * b + n.z * m, m);
}
#else
// h(s, t); dx, dy: screen-space derivatives of st for the mip level (fragment stage).
float bump_height(vec2 st, vec2 dx, vec2 dy) {
#if defined(BUMP_IMAGE)
#ifdef SHADER_STAGE_VERTEX
    vec3 c = textureLod(u_bump_map, fold_mirror(st, u_bump_mirror), 0.0).rgb;
#else
    vec3 c = textureGrad(u_bump_map, fold_mirror(st, u_bump_mirror), dx, dy).rgb;
#endif
#elif defined(BUMP_CHECKER)
    vec3 c = procedural_checker(st, u_bump_scale, u_bump_color0, u_bump_color1);
#elif defined(BUMP_STRIPES)
    vec3 c = procedural_stripes(st, u_bump_scale, u_bump_color0, u_bump_color1);
#elif defined(BUMP_FAKE_SPHERE)
    vec3 c = procedural_fake_sphere(st);
#elif defined(BUMP_NOISE)
    vec3 c = procedural_noise(st, u_bump_scale, u_bump_color0, u_bump_color1, u_bump_seed);
#endif
    return u_bump_strength * dot(c, vec3(0.2126, 0.7152, 0.0722));
}

// m' = normalize(m + ((m × P_t)·h_s − (m × P_s)·h_t) / |P_s × P_t|) for the unit normal m
// (before the two-sided flip) at texture coordinate uv; Pu, Pv: world-space ∂P/∂u, ∂P/∂v.
vec3 bump_normal(vec3 m, vec3 Pu, vec3 Pv, vec2 uv, vec2 dx, vec2 dy) {
    vec2 st = u_bump_st.zw + u_bump_st.xy * uv;
    vec2 d = u_bump_delta;
    float hs = (bump_height(st + vec2(d.x, 0.0), dx, dy) - bump_height(st - vec2(d.x, 0.0), dx, dy)) / (2.0 * d.x);
    float ht = (bump_height(st + vec2(0.0, d.y), dx, dy) - bump_height(st - vec2(0.0, d.y), dx, dy)) / (2.0 * d.y);
    // With P_s = P_u/r_u, P_t = P_v/r_v (r = repeat) the perturbation is
    // ((m × P_v)·h_s·|r_u|·sgn r_v − (m × P_u)·h_t·|r_v|·sgn r_u) / |P_u × P_v|: finite for a
    // zero repeat too. Scaled by σ = max |component| and multiplied through by the area, so
    // that neither tiny nor huge objects under- or overflow.
    // A flat height leaves m exactly as it was.
    if (hs == 0.0 && ht == 0.0) return m;
    vec2 r = u_bump_st.xy;
    float sigma = max(max3(abs(Pu)), max3(abs(Pv)));
    if (!(sigma > 0.0)) return m;
    vec3 pu = Pu / sigma;
    vec3 pv = Pv / sigma;
    float area = length(cross(pu, pv));
    // A vanishing P_s × P_t (sphere poles, cone apex, degenerate UVs): unperturbed.
    if (!(area > 1e-6)) return m;
    vec3 g = cross(m, pv) * (hs * abs(r.x) * sign(r.y)) - cross(m, pu) * (ht * abs(r.y) * sign(r.x));
    return safe_normalize(m * (area * sigma) + g, m);
}
#endif  // BUMP_NORMAL
#endif
