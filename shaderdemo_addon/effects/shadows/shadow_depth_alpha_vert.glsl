#include "vertex_slot.glsl"

/* The shadow caster pass of a material with alpha: as shadow_depth_vert.glsl, with the UVs its image is
 * read at. */
void main()
{
  vec3 position = pos;
  vec3 unused_normal = vec3(0.0, 0.0, 1.0);
  slot_vertex(position, unused_normal);
  v_uv = uv;
  gl_Position = light_view_projection * (object_data.model * vec4(position, 1.0));
}
