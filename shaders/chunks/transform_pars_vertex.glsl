// Transforms. u_model maps object space to camera-relative world space
// (world minus eye, composed in float64 on the host), so far-away scenes keep
// float32 precision; u_view_proj holds the camera's rotation and projection.
// Instanced (USE_INSTANCED), the model and normal matrices are per-instance
// attributes (divisor 1) under the same names.
#ifdef USE_INSTANCED
in mat4 i_model;
in mat3 i_normal_matrix;
#define u_model i_model
#define u_normal_matrix i_normal_matrix
#else
uniform mat4 u_model;
uniform mat3 u_normal_matrix;   // inverse transpose of u_model's 3×3, scaled to unit size
#endif
uniform mat4 u_view_proj;

in vec3 a_position;
out vec3 v_position;            // camera-relative world position of the pixel
#ifdef SHADING_FLAT
in vec3 a_face_normal;          // the triangle's geometric normal (object space)
in vec3 a_centroid;             // the triangle's centroid (object space)
flat out vec3 v_face_normal;
flat out vec3 v_face_position;
#else
in vec3 a_normal;
out vec3 v_normal;
#endif
