#include "wave_lib.glsl"

/* The shadow caster pass: the object's (waved, tessellated) surface seen from the light. */
void main()
{
  vec3 position = pos;
  vec3 unused_normal = vec3(0.0, 0.0, 1.0);
  wave_displace(position, unused_normal);
  gl_Position = light_view_projection * (object_data.model * vec4(position, 1.0));
}
