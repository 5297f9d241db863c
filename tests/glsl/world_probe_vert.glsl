#include "lighting_lib.glsl"
#include "world_radiance_lib.glsl"

/* One point per input: world_radiance(a.xyz, a.w) and world_ambient(b.xyz) of the frame's World, for
 * tests/effects/test_world_light.py to compare with scene/world_maps.py's float64 mirrors. */
void main()
{
  probe_first = vec4(world_radiance(a.xyz, a.w), 0.0);
  probe_second = vec4(world_ambient(b.xyz), 0.0);
  int x = gl_VertexID % width, y = gl_VertexID / width;
  gl_Position = vec4((vec2(x, y) + 0.5) / vec2(width, height) * 2.0 - 1.0, 0.0, 1.0);
  gl_PointSize = 1.0;
}
