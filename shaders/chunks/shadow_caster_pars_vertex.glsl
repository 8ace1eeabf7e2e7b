// Casters drawn from a light (shadow_depth) or projected onto the shadow plane
// (planar_mask): positions, and the uvs of a caster whose texture cuts holes.
#ifdef USE_INSTANCED
in mat4 i_model;                    // object → camera-relative world, per instance (divisor 1)
#define u_model i_model
#else
uniform mat4 u_model;               // object → camera-relative world
#endif
uniform mat4 u_caster_view_proj;    // camera-relative world → clip of this draw
in vec3 a_position;
#ifdef USE_ALPHA_CUTOFF
in vec2 a_uv;
out vec2 v_uv;
#endif
#ifdef USE_PLANAR_PROJECTION
uniform vec4 u_plane;               // camera-relative (n, d), unit n
out float v_plane_distance;         // signed distance of the unprojected point above the plane
#endif
