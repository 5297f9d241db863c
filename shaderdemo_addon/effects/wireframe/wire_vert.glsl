#include "vertex_slot.glsl"

/* Edges of the mesh (moved like its faces), pulled slightly towards the camera so they
 * win the depth test. */
void main()
{
  vec3 position = pos;
  vec3 unused_normal = vec3(0.0, 0.0, 1.0);
  slot_vertex(position, unused_normal);
  gl_Position = object_data.model_view_projection * vec4(position, 1.0);
  gl_Position.z -= depth_bias * gl_Position.w;
}
