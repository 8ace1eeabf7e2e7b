// Constants and numerically safe helpers shared by every stage.
#define BIG 1e30

// Whether this stage evaluates the lighting equation: the vertex stage for
// gouraud, the fragment stage for flat and phong.
#if NUM_LIGHTS > 0 && ((defined(SHADING_GOURAUD) && defined(SHADER_STAGE_VERTEX)) || (!defined(SHADING_GOURAUD) && defined(SHADER_STAGE_FRAGMENT)))
#define LIGHTING_IN_THIS_STAGE
#endif
// Gouraud with shadowed lights: the vertex stage keeps each shadowed light's terms apart and
// the fragment stage weighs them with its visibility, reading the lights' colours for it.
#if defined(SHADING_GOURAUD) && NUM_LIGHTS > 0 && NUM_LIGHT_SHADOWS > 0
#define GOURAUD_SHADOWED_LIGHTS
#endif

float max3(vec3 v) { return max(max(v.x, v.y), v.z); }

// Unit vector along v; `fallback` where v is zero. Scaling by the largest
// component first keeps dot(v, v) from overflowing or underflowing.
vec3 safe_normalize(vec3 v, vec3 fallback) {
    float m = max3(abs(v));
    if (!(m > 0.0)) return fallback;
    v /= m;
    return v * inversesqrt(dot(v, v));
}

// x^k for x in [0, 1] with x^0 = 1 for every x (GLSL's pow(0, 0) is undefined).
float safe_pow(float x, float k) {
    if (k == 0.0) return 1.0;
    if (x <= 0.0) return 0.0;
    return exp2(k * log2(min(x, 1.0)));
}

// (1 − x)^k for x in [0, 1] with x^0 = 1: near x = 0, ln(1 − x) comes from its series
// (GLSL has no log1p), so a cone's exponent keeps its falloff where 1 − x rounds to 1.
float pow_one_minus(float x, float k) {
    if (k == 0.0) return 1.0;
    if (!(x < 1.0)) return 0.0;
    x = max(x, 0.0);
    float ln = x < 1e-3 ? -x * (1.0 + x * (0.5 + x * (1.0 / 3.0))) : log(1.0 - x);
    return exp(max(k * ln, -200.0));
}

// smoothstep that tolerates e0 == e1 (a hard step there).
float safe_smoothstep(float e0, float e1, float x) {
    float w = e1 - e0;
    if (!(w > 0.0)) return x >= e1 ? 1.0 : 0.0;
    float t = clamp((x - e0) / w, 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}
