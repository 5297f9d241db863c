/* Pass inspector: show one of the frame's targets full-frame, remapped for display by `mode`, an
 * INSPECT_MODE_* code (Python's: effects/inspector DISPLAY_MODES): colour as is; shadow-map depth
 * as grey (near bright); scene depth as grey from its view distance; normals as colour
 * (n * 0.5 + 0.5); coverage over white. */
#include "depth_lib.glsl"

void main()
{
  vec2 uv = gl_FragCoord.xy * inverse_size;
  vec4 value = texture(source, uv);
  if (mode == INSPECT_MODE_COLOR) {
    out_color = value;
  }
  else if (mode == INSPECT_MODE_SHADOW_DEPTH) {
    out_color = vec4(vec3(1.0 - value.r), 1.0);
  }
  else if (mode == INSPECT_MODE_SCENE_DEPTH) {
    float distance = abs(view_depth(value.r));
    out_color = vec4(vec3(value.r >= 1.0 ? 0.0 : 1.0 - clamp(distance / max(far_distance, 1e-6), 0.0, 1.0)), 1.0);
  }
  else if (mode == INSPECT_MODE_NORMALS) {
    /* alpha holds the screen-outline id; a unit normal, unlike the cleared 0, marks a surface */
    out_color = vec4((dot(value.rgb, value.rgb) > 0.25) ? value.rgb * 0.5 + 0.5 : vec3(0.0), 1.0);
  }
  else { /* INSPECT_MODE_COVERAGE */
    out_color = vec4(mix(vec3(1.0), value.rgb, clamp(value.a, 0.0, 1.0)), 1.0);
  }
}
