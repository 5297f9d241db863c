/* Rim light (effects/rim), the filler of the lit-terms slot: colour x strength x t^power, where t is how
 * far the point is into the outer `width` of 1 - N.V (0 facing the viewer, 1 at the silhouette).
 * object_data.rim_color = (colour, strength), rim_shape = (width, power). Mirrored in float64 by
 * effects/rim: rim_reference. */

#include "surface_point.glsl"

vec3 rim_lit_term(SurfacePoint s)
{
  float width = object_data.rim_shape.x;
  if (width <= 0.0) {
    return vec3(0.0);
  }
  float facing = 1.0 - clamp(dot(s.normal, s.view), 0.0, 1.0);
  float t = clamp((facing - (1.0 - width)) / width, 0.0, 1.0);
  /* pow(0, p) is 0 for p > 0 (the boundary keeps p >= MIN_POWER); never pow(0, 0) */
  return object_data.rim_color.rgb * (object_data.rim_color.w * pow(t, max(object_data.rim_shape.y, 1e-3)));
}
