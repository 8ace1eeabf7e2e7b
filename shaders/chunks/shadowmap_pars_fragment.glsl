// Shadow maps (SHADOW_TECHNIQUE_MAP): what the lookups of the shadowed lights read.
#include <shadow_count>
#if NUM_LIGHT_SHADOWS > 0 && defined(SHADOW_TECHNIQUE_MAP)
// xyz: camera-relative light position (w = 1) or unit vector towards the light (w = 0).
// (Not the Lights block's: the shadow layer reads it in programs that declare no lights.)
uniform vec4 u_shadow_light[NUM_LIGHT_SHADOWS];
// The geometric normal facing the viewer, set by shadowmap_fragment.
vec3 shadow_normal = vec3(0.0, 1.0, 0.0);
uniform sampler2DShadow u_shadow_map[NUM_LIGHT_SHADOWS];
// Camera-relative world → light clip (directional and spot lights).
uniform mat4 u_shadow_matrix[NUM_LIGHT_SHADOWS];
// x: texel world size per unit of clip w (point: of face depth); y: normal offset in texels;
// z: explicit bias in scene units (< 0: automatic); w: 1 / texels per face side.
uniform vec4 u_shadow_params[NUM_LIGHT_SHADOWS];
uniform vec2 u_shadow_depth_range[NUM_LIGHT_SHADOWS];   // point lights: near, far
// Unit depth axis of a directional or spot buffer (the clip-w row of its matrix; for
// orthographic buffers, the direction towards the light), computed on the host.
uniform vec3 u_shadow_axis[NUM_LIGHT_SHADOWS];
#ifdef SHADOW_CLIP_PER_VERTEX
in vec4 v_shadow_clip[NUM_MATRIX_LIGHT_SHADOWS];   // M·(P, 1), matrix index j (shadowmap_vertex)
#endif
#endif
