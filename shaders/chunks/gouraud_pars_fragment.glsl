#if defined(SHADING_GOURAUD) && NUM_LIGHTS > 0
in vec3 v_diffuse_front;
in vec3 v_specular_front;
in vec3 v_diffuse_back;
in vec3 v_specular_back;
#ifdef GOURAUD_SHADOWED_LIGHTS
in vec4 v_shadowed_terms[NUM_LIGHT_SHADOWS];

// I_d and I_s of shadowed light k, from the Lights block.
void shadowed_light_colours(int k, out vec3 Id, out vec3 Is) {
    Id = vec3(0.0);
    Is = vec3(0.0);
#if NUM_DIR_LIGHT_SHADOWS > 0
    if (SHADOW_IS(DIR, k)) { Id = dir_lights[SHADOW_LIGHT(DIR, k)].diffuse.rgb; Is = dir_lights[SHADOW_LIGHT(DIR, k)].specular.rgb; }
#endif
#if NUM_POINT_LIGHT_SHADOWS > 0
    if (SHADOW_IS(POINT, k)) { Id = point_lights[SHADOW_LIGHT(POINT, k)].diffuse.rgb; Is = point_lights[SHADOW_LIGHT(POINT, k)].specular.rgb; }
#endif
#if NUM_SPOT_LIGHT_SHADOWS > 0
    if (SHADOW_IS(SPOT, k)) { Id = spot_lights[SHADOW_LIGHT(SPOT, k)].diffuse.rgb; Is = spot_lights[SHADOW_LIGHT(SPOT, k)].specular.rgb; }
#endif
}
#endif
#endif
