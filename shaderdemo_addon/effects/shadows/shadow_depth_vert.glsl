#include "vertex_slot.glsl"

/* The shadow caster pass: the object's (moved by the vertex slot, tessellated) surface seen from the light. */
void main()
{
  vec3 position = pos;
  vec3 unused_normal = vec3(0.0, 0.0, 1.0);
  slot_vertex(position, unused_normal);
  gl_Position = light_view_projection * (object_data.model * vec4(position, 1.0));
}
