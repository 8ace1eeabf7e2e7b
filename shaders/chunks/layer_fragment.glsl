    // The terms of the equation, each with its material coefficients.
    vec3 ambient_term = u_ambient_term;
#ifdef USE_EMISSION_MAP
    ambient_term += emission_term;     // k_e ⊙ E: u_ambient_term holds the ambient part alone
#endif
#ifdef USE_DIFFUSE
    vec3 diffuse_term = min(u_kd * direct.diffuse, vec3(BIG));
#else
    vec3 diffuse_term = vec3(0.0);
#endif
#ifdef USE_SPECULAR
    vec3 specular_term = min(u_ks * direct.specular, vec3(BIG));
#else
    vec3 specular_term = vec3(0.0);
#endif
#ifdef USE_VERTEX_COLOR
    // The vertex colour is the surface colour C of k_a and k_d: it modulates as a texture does.
    ambient_term *= v_color;
    diffuse_term *= v_color;
#endif
#if defined(TEXTURE_MODE_MODULATE)
    // modulate: T ⊙ (emission + ambient + diffuse) + specular (highlights keep the light's colour).
    ambient_term *= texture_color;
    diffuse_term *= texture_color;
#elif defined(TEXTURE_MODE_REPLACE)
    ambient_term = texture_color;   // replace (a glowing object): I = T
#endif
    vec3 color;
#if defined(LAYER_COMBINED)
    color = ambient_term + diffuse_term + specular_term;
#elif defined(LAYER_AMBIENT)
    color = ambient_term;
#elif defined(LAYER_DIFFUSE)
    color = diffuse_term;
#elif defined(LAYER_SPECULAR)
    color = specular_term;
#elif defined(LAYER_NORMAL)
    color = 0.5 * (N + 1.0);
#elif defined(LAYER_DEPTH)
    float eye_depth = dot(v_position, u_view_forward);
    color = vec3(clamp((u_depth_range.y - eye_depth) / (u_depth_range.y - u_depth_range.x), 0.0, 1.0));
#elif defined(LAYER_UV)
    color = vec3(fract(lookup_st), 0.0);
#elif defined(LAYER_SHADOW)
#if NUM_LIGHT_SHADOWS > 0
    color = vec3(shadow_mean_visibility(v_position));
#else
    color = vec3(1.0);
#endif
#endif
