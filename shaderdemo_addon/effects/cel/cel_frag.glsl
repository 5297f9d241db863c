#include "lighting_lib.glsl"
#include "cel_lib.glsl"
#include "surface_lib.glsl"

/* CEL: the Lambert light of every sun, spot and point light, summed and clamped, then
 * quantised into bands (the original: > 0.95 -> 1.0, > 0.5 -> 0.7, > 0.05 -> 0.35, else
 * 0.2). Thresholds arrive sorted from high to low; an intensity exactly at a threshold
 * falls in the band below it (`>`, as in the original). Coloured light keeps its hue: the
 * band factor scales base x (light / intensity); the lit-terms slot adds to the banded colour. */

void main()
{
  SurfacePoint s = surface_point();
  slot_normal(s);
  compute_shadows(s.position, s.normal);
  vec3 diffuse, specular;
  local_lights(s.normal, s.position, diffuse, specular);
  vec3 light = clamp(sun_lambert(s.normal, s.position) + diffuse, 0.0, 1.0);
  float intensity = max(light.r, max(light.g, light.b));
  vec3 hue = (intensity > 1e-6) ? light / intensity : vec3(1.0);
  /* fwidth in uniform control flow; a width of 0 (flat surfaces) gives the hard rule. */
  float soft_width = (cel_soft != 0) ? 0.75 * fwidth(intensity) : 0.0;
  vec3 color = s.base.rgb * hue * cel_factor(intensity, soft_width) + slot_lit_terms(s);
  slot_after_lighting(s, color);
  surface_alpha_test(s.base.a); /* after fwidth, which needs every fragment of the quad */
  out_color = surface_final_color(color, s.base.a); /* + emission */
  write_surface_outputs(s.normal, light, color); /* the light before the bands (clamped to [0, 1]) */
  write_render_passes(s.normal, s.base.rgb, color, true, 0.0, float(cel_band(intensity) + 1));
}
