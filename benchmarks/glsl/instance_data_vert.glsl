#include "instance_data_lib.glsl"

/* bench_instance_data.py: one icosphere instance per gl_InstanceID, placed by its block. */
void main()
{
  int instance = object_base + gl_InstanceID;
  v_instance = instance;
  vec4 world = block_mat4(instance, 0) * vec4(pos, 1.0);
  v_normal = mat3(block_mat4(instance, 4)) * nor;
  v_world = world.xyz;
  gl_Position = block_mat4(instance, 8) * vec4(pos, 1.0);
}
