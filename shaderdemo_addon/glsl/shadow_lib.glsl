/* Shadow-map lookups, compared in GLSL (a SHADOW_2D sampler does not compare on llvmpipe).
 * Compiled in only when the frame has shadow maps: SHADOW_COUNT (1..MAX_SHADOWS) maps, each
 * read through its own sampler with a compile-time index (llvmpipe runs every branch, so a
 * run-time choice of sampler would read all four). A point outside a light's frustum is lit. */

#define SHADOW_FILTER_NONE 0
#define SHADOW_FILTER_PCF3 1
#define SHADOW_FILTER_PCF5 2
#define SHADOW_FILTER_POISSON 3

#ifdef SHADOW_COUNT
float shadow_visible[MAX_SHADOWS];
#endif

/* Window depth [0, 1] -> distance along the light's axis, in world units. */
float shadow_linear_depth(ShadowData s, float window_depth)
{
  float near = s.depth.x, far = s.depth.y;
  if (s.depth.z < 0.5) {
    return near + window_depth * (far - near);
  }
  /* n f / ((1 - w) f + w n): the usual 2nf / (f + n - ndc (f - n)) without its cancellation */
  return near * far / max((1.0 - window_depth) * far + window_depth * near, 1e-30);
}

/* Distance along the light's axis -> window depth: the inverse of shadow_linear_depth, so a
 * biased receiver is compared with the stored depths directly (no division per tap). */
float shadow_window_depth(ShadowData s, float linear_depth)
{
  float near = s.depth.x, far = s.depth.y;
  if (s.depth.z < 0.5) {
    return (linear_depth - near) / max(far - near, 1e-30);
  }
  return far * (linear_depth - near) / max(linear_depth * (far - near), 1e-30);
}

#ifdef SHADOW_COUNT
/* 1 where the light reaches world_position, 0 in shadow, in between at filtered edges. */
float shadow_map_visibility(sampler2D map, ShadowData s, vec3 world_position, vec3 normal)
{
  vec3 to_light = (s.light.w > 0.5) ? safe_normalize(s.light.xyz - world_position, normal) : s.light.xyz;
  float cos_theta = clamp(dot(normal, to_light), 0.0, 1.0);
  if (cos_theta <= 0.0) {
    return 1.0; /* facing away: the light adds nothing anyway */
  }
  float sin_theta = sqrt(max(1.0 - cos_theta * cos_theta, 0.0));
  float tan_theta = min(sin_theta / max(cos_theta, 1e-3), 10.0);
  vec4 probe = s.light_view_projection * vec4(world_position, 1.0);
  float texel_world = s.texel.x * ((s.depth.z > 0.5) ? max(probe.w, 0.0) : 1.0);
  /* normal offset: look the point up a little off the surface, more at grazing angles */
  vec4 clip = s.light_view_projection * vec4(world_position + normal * (s.bias.z * texel_world * sin_theta), 1.0);
  if (clip.w <= 1e-30) {
    return 1.0; /* behind a spot light */
  }
  vec3 ndc = clip.xyz / clip.w; /* divide by w (the original divided by z) */
  vec2 uv = ndc.xy * 0.5 + 0.5;
  float window_depth = ndc.z * 0.5 + 0.5;
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || window_depth > 1.0 || window_depth < 0.0) {
    return 1.0;
  }
  float receiver = shadow_window_depth(
      s, shadow_linear_depth(s, window_depth) - (s.bias.x + s.bias.y * tan_theta) * texel_world);
  int resolution = int(s.depth.w);
  vec2 texel_position = uv * float(resolution);
  ivec2 last = ivec2(resolution - 1);
  float lit = 0.0;
  /* SHADOW_FILTER is compile-time: only the chosen filter's fetches are in the shader, and its
   * loops unroll (a run-time choice made llvmpipe run Poisson and PCF for every pixel) */
#  if SHADOW_FILTER == SHADOW_FILTER_POISSON
  const vec2 disc[12] = vec2[12](vec2(-0.326, -0.406), vec2(-0.840, -0.074), vec2(-0.696, 0.457),
                                 vec2(-0.203, 0.621), vec2(0.962, -0.195), vec2(0.473, -0.480),
                                 vec2(0.519, 0.767), vec2(0.185, -0.893), vec2(0.507, 0.064),
                                 vec2(0.896, 0.412), vec2(-0.322, -0.933), vec2(-0.792, -0.598));
  for (int i = 0; i < 12; i++) {
    ivec2 t = clamp(ivec2(texel_position + disc[i] * 2.0), ivec2(0), last);
    lit += (receiver <= texelFetch(map, t, 0).r) ? 1.0 : 0.0;
  }
  return lit / 12.0;
#  else
#    if SHADOW_FILTER == SHADOW_FILTER_PCF5
  const int radius = 2;
#    elif SHADOW_FILTER == SHADOW_FILTER_PCF3
  const int radius = 1;
#    else
  const int radius = 0;
#    endif
  ivec2 centre = ivec2(texel_position);
  for (int y = -radius; y <= radius; y++) {
    for (int x = -radius; x <= radius; x++) {
      ivec2 t = clamp(centre + ivec2(x, y), ivec2(0), last);
      lit += (receiver <= texelFetch(map, t, 0).r) ? 1.0 : 0.0;
    }
  }
  return lit / float((2 * radius + 1) * (2 * radius + 1));
#  endif
}
#endif

/* Fill shadow_visible[] for this point: once per pixel, before the light loops. */
void compute_shadows(vec3 world_position, vec3 normal)
{
#ifdef SHADOW_COUNT
  for (int i = 0; i < MAX_SHADOWS; i++) {
    shadow_visible[i] = 1.0;
  }
  if (receive_shadows != 0) {
    shadow_visible[0] = shadow_map_visibility(shadow_map_0, frame.shadows[0], world_position, normal);
#  if SHADOW_COUNT > 1
    shadow_visible[1] = shadow_map_visibility(shadow_map_1, frame.shadows[1], world_position, normal);
#  endif
#  if SHADOW_COUNT > 2
    shadow_visible[2] = shadow_map_visibility(shadow_map_2, frame.shadows[2], world_position, normal);
#  endif
#  if SHADOW_COUNT > 3
    shadow_visible[3] = shadow_map_visibility(shadow_map_3, frame.shadows[3], world_position, normal);
#  endif
  }
#endif
}

float shadow_visibility(int slot)
{
#ifdef SHADOW_COUNT
  return (slot >= 0 && slot < MAX_SHADOWS) ? shadow_visible[slot] : 1.0;
#else
  return 1.0; /* no shadow maps this frame: nothing to look up */
#endif
}
