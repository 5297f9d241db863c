#include "wave_lib.glsl"

/* One point per vertex at texel (id % width, id / width): exposes the GPU's waved
 * position and normal for comparison with the float64 reference. */
void main()
{
  vec3 position = pos;
  vec3 normal = nor;
  wave_displace(position, normal);
  probe_position = position;
  probe_normal = normal;
  int x = gl_VertexID % width, y = gl_VertexID / width;
  vec2 size = vec2(width, height);
  gl_Position = vec4((vec2(x, y) + 0.5) / size * 2.0 - 1.0, 0.0, 1.0);
  gl_PointSize = 1.0;
}
