// Point lights' buffers: a 3 × 2 atlas of 90° faces (forward, up), face f at tile (f % 3, f / 3);
// the tables are renderer/shadows/buffers.py CUBE_FACES, defined by the composer (SPEC_DEFINES).
#if NUM_POINT_LIGHT_SHADOWS > 0 && defined(SHADOW_TECHNIQUE_MAP)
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
#endif
