// Per-object material: uniforms, or (USE_INSTANCED) per-instance attributes that the vertex
// stage reads and passes unchanged (flat) to the fragment stage; the names u_* stand for
// either, so the chunks that compute read one spelling.
#ifndef USE_INSTANCED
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
#elif defined(SHADER_STAGE_VERTEX)
in vec3 i_ambient_term;
flat out vec3 v_ambient_term;
#ifdef USE_DIFFUSE
in vec3 i_kd;
flat out vec3 v_kd;
#endif
#ifdef USE_SPECULAR
in vec4 i_specular;            // (k_s, shininess) in one location: a flat bump-mapped program reads 16
flat out vec3 v_ks;
#if defined(LIGHTING_IN_THIS_STAGE)
#define u_shininess i_specular.w
#else
flat out float v_shininess;
#endif
#endif
#else
flat in vec3 v_ambient_term;
#define u_ambient_term v_ambient_term
#ifdef USE_DIFFUSE
flat in vec3 v_kd;
#define u_kd v_kd
#endif
#ifdef USE_SPECULAR
flat in vec3 v_ks;
#define u_ks v_ks
#if defined(LIGHTING_IN_THIS_STAGE)
flat in float v_shininess;
#define u_shininess v_shininess
#endif
#endif
#endif
