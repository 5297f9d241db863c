#include "instance_data_lib.glsl"

/* bench_instance_data.py: Lambert of one sun, the colour from the instance's block (its 14th vec4). */
void main()
{
  vec3 n = normalize(v_normal);
  float lambert = max(dot(n, normalize(vec3(0.3, -0.4, 1.0))), 0.0);
  out_color = vec4(block_vec4(v_instance, 13).rgb * (0.2 + lambert), 1.0);
}
