// Surface tangents ∂P/∂u, ∂P/∂v (object space) for bump mapping: per vertex
// for smooth shading, the triangle's own (and its centroid's uv) for flat.
#ifdef USE_BUMP
#ifdef SHADING_FLAT
in vec3 a_face_tangent_u;
in vec3 a_face_tangent_v;
in vec2 a_centroid_uv;
flat out vec3 v_face_tangent_u;
flat out vec3 v_face_tangent_v;
flat out vec2 v_face_uv;
#else
in vec3 a_tangent_u;
in vec3 a_tangent_v;
#ifndef SHADING_GOURAUD
out vec3 v_tangent_u;
out vec3 v_tangent_v;
#endif
#endif
#endif
