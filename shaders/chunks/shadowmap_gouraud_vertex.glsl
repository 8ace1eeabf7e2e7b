#if defined(SHADING_GOURAUD) && NUM_LIGHTS > 0 && NUM_LIGHT_SHADOWS > 0
    {
        vec3 n, V;
        gouraud_frame(n, V);
        for (int k = 0; k < NUM_LIGHT_SHADOWS; ++k) {
            shadow_select = k;
            DirectTerms f = direct_lighting(v_position, n, V, v_position);
            DirectTerms b = direct_lighting(v_position, -n, V, v_position);
            vec3 Id = vec3(0.0), Is = vec3(0.0);
#if NUM_DIR_LIGHT_SHADOWS > 0
            if (k < NUM_DIR_LIGHT_SHADOWS) { Id = dir_lights[k].diffuse.rgb; Is = dir_lights[k].specular.rgb; }
#endif
#if NUM_POINT_LIGHT_SHADOWS > 0
            if (k >= NUM_DIR_LIGHT_SHADOWS && k < NUM_DIR_LIGHT_SHADOWS + NUM_POINT_LIGHT_SHADOWS) {
                Id = point_lights[k - NUM_DIR_LIGHT_SHADOWS].diffuse.rgb;
                Is = point_lights[k - NUM_DIR_LIGHT_SHADOWS].specular.rgb;
            }
#endif
#if NUM_SPOT_LIGHT_SHADOWS > 0
            if (k >= NUM_DIR_LIGHT_SHADOWS + NUM_POINT_LIGHT_SHADOWS) {
                Id = spot_lights[k - NUM_DIR_LIGHT_SHADOWS - NUM_POINT_LIGHT_SHADOWS].diffuse.rgb;
                Is = spot_lights[k - NUM_DIR_LIGHT_SHADOWS - NUM_POINT_LIGHT_SHADOWS].specular.rgb;
            }
#endif
            // The light's term is its colour times a scalar: keep the scalar.
            float cd = max3(Id), cs = max3(Is);
            v_shadowed_terms[k] = vec4(cd > 0.0 ? max3(f.diffuse) / cd : 0.0, cs > 0.0 ? max3(f.specular) / cs : 0.0,
                                       cd > 0.0 ? max3(b.diffuse) / cd : 0.0, cs > 0.0 ? max3(b.specular) / cs : 0.0);
        }
        shadow_select = -1;
    }
#endif
