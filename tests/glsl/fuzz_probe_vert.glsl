#include "lighting_lib.glsl"
#include "cel_lib.glsl"
#include "wave_lib.glsl"

/* One point per input: evaluates the shared GLSL functions on the inputs (a, b, c) and writes
 * the results into two float targets, for tests/core/test_fuzz.py to compare with float64. */
void main()
{
  LocalLight light;
  light.position = vec4(0.0, 0.0, 0.0, b.z);      /* radius */
  light.direction = vec4(0.0, 0.0, -1.0, a.w);    /* 1 - cos(half angle) */
  light.color = vec4(1.0, 1.0, 1.0, b.x);         /* blend width */
  light.params = vec4(a.y, b.y, 0.0, 1.0);        /* range, fall-off */
  light.extra = vec4(-1.0);
  probe_first = vec4(range_falloff(a.x, a.y), spot_cone(a.z, a.w, b.x), local_attenuation(light, a.x),
                     shadow_linear_depth(c.x, c.y, c.z, c.w)); /* near, far, perspective, window depth */
  vec3 unit = safe_normalize(vec3(b.w, c.x, c.y), vec3(0.0, 0.0, 1.0));
  probe_second = vec4(unit, cel_factor(a.x, 0.0));
  int x = gl_VertexID % width, y = gl_VertexID / width;
  gl_Position = vec4((vec2(x, y) + 0.5) / vec2(width, height) * 2.0 - 1.0, 0.0, 1.0);
  gl_PointSize = 1.0;
}
