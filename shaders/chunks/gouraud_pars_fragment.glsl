#if defined(SHADING_GOURAUD) && NUM_LIGHTS > 0
in vec3 v_diffuse_front;
in vec3 v_specular_front;
in vec3 v_diffuse_back;
in vec3 v_specular_back;
#endif
