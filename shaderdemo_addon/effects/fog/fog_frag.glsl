/* Depth fog: the fog colour over the frame by view distance, premultiplied (drawn with the
 * ALPHA_PREMULT blend, so the frame keeps (1 - amount) of itself). t = 0 at fog_start, 1 at fog_end;
 * FOG_FALLOFF_LINEAR: clamp(t, 0, 1); FOG_FALLOFF_EXPONENTIAL: 1 - exp(-3 t) (95 % at the end); both
 * times the density. end <= start is a step at start. Mirrored in float64 by effects/fog: fog_reference. */
#include "depth_lib.glsl"

void main()
{
  float window_depth = texelFetch(depth_texture, ivec2(gl_FragCoord.xy), 0).r;
  float amount;
  if (window_depth >= 1.0) {
    amount = fog_background != 0 ? density : 0.0;
  }
  else {
    float t = max(view_depth(window_depth) - fog_start, 0.0) / max(fog_end - fog_start, 1e-6);
    amount = density * (falloff == FOG_FALLOFF_LINEAR ? clamp(t, 0.0, 1.0) : 1.0 - exp(-3.0 * min(t, 64.0)));
  }
  out_color = vec4(fog_color * amount, amount);
}
