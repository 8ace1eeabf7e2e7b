// Per-object material uniforms.
uniform vec3 u_ambient_term;   // emission + k_a ⊙ (I_a + Σ A_i), computed in float64 on the host
#if defined(USE_DIFFUSE) && defined(SHADER_STAGE_FRAGMENT)
uniform vec3 u_kd;
#endif
#ifdef USE_SPECULAR
#if defined(SHADER_STAGE_FRAGMENT)
uniform vec3 u_ks;
#endif
#if defined(LIGHTING_IN_THIS_STAGE)
uniform float u_shininess;
#endif
#endif
