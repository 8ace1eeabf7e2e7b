// The light uniform block (std140, vec4 members only). Positions and
// directions are camera-relative world coordinates (world minus eye).
#if NUM_LIGHTS > 0 && (defined(LIGHTING_IN_THIS_STAGE) || defined(GOURAUD_SHADOWED_LIGHTS))
#if NUM_DIR_LIGHTS > 0
struct DirLight {
    vec4 to_light;     // xyz: unit L, towards the light
    vec4 diffuse;      // rgb: I_d = color × intensity
    vec4 specular;     // rgb: I_s = specular × intensity
};
#endif
#if NUM_POINT_LIGHTS > 0
struct PointLight {
    vec4 position;
    vec4 diffuse;
    vec4 specular;
    vec4 attenuation;  // xyz: c, l, q
};
#endif
#if NUM_SPOT_LIGHTS > 0
struct SpotLight {
    vec4 position;
    vec4 direction;    // xyz: unit D (the way the light travels); w: exponent ε
    vec4 diffuse;
    vec4 specular;
    vec4 attenuation;  // xyz: c, l, q
    vec4 cone;         // x: 1 − cos(cutoff), y: 1 − cos(cutoff·(1−penumbra)), z: penumbra
};
#endif
layout(std140) uniform Lights {
#if NUM_DIR_LIGHTS > 0
    DirLight dir_lights[NUM_DIR_LIGHTS];
#endif
#if NUM_POINT_LIGHTS > 0
    PointLight point_lights[NUM_POINT_LIGHTS];
#endif
#if NUM_SPOT_LIGHTS > 0
    SpotLight spot_lights[NUM_SPOT_LIGHTS];
#endif
};
#endif
