#include "lighting_lib.glsl"
#include "cel_lib.glsl"
#include "surface_lib.glsl"

/* CEL: the Lambert light of every sun, spot and point light, summed and clamped, then
 * quantised into bands (the original: > 0.95 -> 1.0, > 0.5 -> 0.7, > 0.05 -> 0.35, else
 * 0.2). Thresholds arrive sorted from high to low; an intensity exactly at a threshold
 * falls in the band below it (`>`, as in the original). Coloured light keeps its hue: the
 * band factor scales base x (light / intensity). */

void main()
{
  vec3 n = surface_normal();
  vec4 base = surface_base_color();
  compute_shadows(v_world_position, n);
  vec3 diffuse, specular;
  local_lights(n, v_world_position, diffuse, specular);
  vec3 light = clamp(sun_lambert(n, v_world_position) + diffuse, 0.0, 1.0);
  float intensity = max(light.r, max(light.g, light.b));
  vec3 hue = (intensity > 1e-6) ? light / intensity : vec3(1.0);
  /* fwidth in uniform control flow; a width of 0 (flat surfaces) gives the hard rule. */
  float soft_width = (cel_soft != 0) ? 0.75 * fwidth(intensity) : 0.0;
  vec3 color = base.rgb * hue * cel_factor(intensity, soft_width);
  surface_alpha_test(base.a); /* after fwidth, which needs every fragment of the quad */
  out_color = surface_final_color(color, base.a); /* + emission */
  write_surface_outputs(n, light, color); /* the light before the bands (clamped to [0, 1]) */
  write_render_passes(n, base.rgb, color, true, 0.0, float(cel_band(intensity) + 1));
}
