#include "vertex_slot.glsl"

/* Object space (moved by the vertex slot) -> world -> clip; normals by the cofactor matrix. */
void main()
{
  vec3 position = pos;
  vec3 normal = nor;
  v_object_index = OBJECT_INDEX; /* this instance's object, for the fragment stage's object_data */
  slot_vertex(position, normal);
  vec4 world = object_data.model * vec4(position, 1.0);
  v_world_position = world.xyz;
  v_normal = mat3(object_data.normal_matrix) * normal;
  v_uv = uv;
  v_color = col;
  gl_Position = object_data.model_view_projection * vec4(position, 1.0);
  slot_vertex_outputs();
}
