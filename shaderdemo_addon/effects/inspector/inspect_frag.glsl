/* Pass inspector: show one of the frame's targets full-frame, remapped for display by `mode`, an
 * INSPECT_MODE_* code (Python's: effects/inspector DISPLAY_MODES): colour as is; shadow-map depth
 * as grey (near bright); scene depth as grey from its view distance; normals as colour
 * (n * 0.5 + 0.5); coverage over white. A render pass (the Render Pass stage): `component` picks
 * one component of the target (0..3), or every one (-1), or the colour opaque (-2); its depth
 * (view distance) as grey (near bright, black where nothing was drawn), a value as grey, an index
 * as a false colour (0 black, each whole number its own hue), a position as colour (world units
 * over far_distance, around mid grey). */
#include "depth_lib.glsl"

vec3 index_color(float index)
{
  float i = floor(index + 0.5);
  if (i <= 0.0) {
    return vec3(0.0);
  }
  vec3 hue = fract(vec3(i * 0.61803398875) + vec3(0.0, 2.0 / 3.0, 1.0 / 3.0)); /* golden-ratio hue steps */
  return clamp(abs(hue * 6.0 - 3.0) - 1.0, 0.0, 1.0) * (0.6 + 0.4 * fract(i * 0.377));
}

vec4 render_pass_display(vec4 value)
{
  float x = (component >= 0) ? value[component] : value.r;
  if (mode == INSPECT_MODE_PASS_DEPTH) {
    return vec4(vec3(x >= 1e9 ? 0.0 : 1.0 - clamp(x / max(far_distance, 1e-6), 0.0, 1.0)), 1.0);
  }
  if (mode == INSPECT_MODE_PASS_VALUE) {
    return vec4(vec3(clamp(x, 0.0, 1.0)), 1.0);
  }
  if (mode == INSPECT_MODE_PASS_INDEX) {
    return vec4(index_color(x), 1.0);
  }
  return vec4(clamp(value.rgb / max(far_distance, 1e-6) * 0.5 + 0.5, 0.0, 1.0), 1.0); /* INSPECT_MODE_PASS_POSITION */
}

void main()
{
  vec2 uv = gl_FragCoord.xy * inverse_size;
  bool same_size = all(equal(textureSize(source, 0), ivec2(round(1.0 / inverse_size))));
  /* a target of the frame's size exactly as it is (a filtered fetch mixes neighbours by ~1e-6) */
  vec4 value = same_size ? texelFetch(source, ivec2(gl_FragCoord.xy), 0) : texture(source, uv);
  if (mode == INSPECT_MODE_COLOR) {
    value = (component >= 0) ? vec4(vec3(value[component]), 1.0) : value;
    out_color = (component == -2) ? vec4(value.rgb, 1.0) : value;
  }
  else if (mode >= INSPECT_MODE_PASS_DEPTH) {
    out_color = render_pass_display(value);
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
