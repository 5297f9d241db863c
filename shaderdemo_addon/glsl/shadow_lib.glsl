/* Shadow-map lookups, compared in GLSL (a SHADOW_2D sampler does not compare on llvmpipe).
 * Mirrored by effects/shadows.py. A point outside the light's frustum is lit. */

#define SHADOW_FILTER_NONE 0
#define SHADOW_FILTER_PCF3 1
#define SHADOW_FILTER_PCF5 2
#define SHADOW_FILTER_POISSON 3

float shadow_map_depth(int slot, ivec2 texel)
{
  if (slot == 0) {
    return texelFetch(shadow_map_0, texel, 0).r;
  }
  if (slot == 1) {
    return texelFetch(shadow_map_1, texel, 0).r;
  }
  if (slot == 2) {
    return texelFetch(shadow_map_2, texel, 0).r;
  }
  return texelFetch(shadow_map_3, texel, 0).r;
}

/* Window depth [0, 1] -> distance along the light's axis, in world units. */
float shadow_linear_depth(ShadowData s, float window_depth)
{
  float near = s.depth.x, far = s.depth.y;
  if (s.depth.z < 0.5) {
    return near + window_depth * (far - near);
  }
  float ndc = window_depth * 2.0 - 1.0;
  return 2.0 * near * far / max(far + near - ndc * (far - near), 1e-30);
}

/* 1 where the light reaches world_position, 0 in shadow, in between at filtered edges. */
float shadow_visibility(int slot, vec3 world_position, vec3 normal, vec3 to_light)
{
  if (slot < 0 || slot >= MAX_SHADOWS || receive_shadows == 0) {
    return 1.0;
  }
  ShadowData s = frame.shadows[slot];
  float cos_theta = clamp(dot(normal, to_light), 0.0, 1.0);
  float sin_theta = sqrt(max(1.0 - cos_theta * cos_theta, 0.0));
  float tan_theta = min(sin_theta / max(cos_theta, 1e-3), 10.0);
  vec4 probe = s.light_view_projection * vec4(world_position, 1.0);
  float distance_scale = (s.depth.z > 0.5) ? max(probe.w, 0.0) : 1.0;
  float texel_world = s.texel.x * distance_scale;
  /* normal offset: look the point up a little off the surface, more at grazing angles */
  vec3 offset_position = world_position + normal * (s.bias.z * texel_world * sin_theta);
  vec4 clip = s.light_view_projection * vec4(offset_position, 1.0);
  if (clip.w <= 1e-30) {
    return 1.0; /* behind a spot light */
  }
  vec3 ndc = clip.xyz / clip.w; /* divide by w (the original divided by z) */
  vec2 uv = ndc.xy * 0.5 + 0.5;
  float window_depth = ndc.z * 0.5 + 0.5;
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || window_depth > 1.0 || window_depth < 0.0) {
    return 1.0;
  }
  float receiver = shadow_linear_depth(s, window_depth) - (s.bias.x + s.bias.y * tan_theta) * texel_world;
  int resolution = int(s.depth.w);
  vec2 texel_position = uv * float(resolution);
  ivec2 centre = ivec2(texel_position);
  int filter_mode = int(s.bias.w + 0.5);
  int radius = (filter_mode == SHADOW_FILTER_PCF3) ? 1 : (filter_mode == SHADOW_FILTER_PCF5) ? 2 : 0;
  float lit = 0.0, taps = 0.0;
  if (filter_mode == SHADOW_FILTER_POISSON) {
    const vec2 disc[12] = vec2[12](vec2(-0.326, -0.406), vec2(-0.840, -0.074), vec2(-0.696, 0.457),
                                   vec2(-0.203, 0.621), vec2(0.962, -0.195), vec2(0.473, -0.480),
                                   vec2(0.519, 0.767), vec2(0.185, -0.893), vec2(0.507, 0.064),
                                   vec2(0.896, 0.412), vec2(-0.322, -0.933), vec2(-0.792, -0.598));
    for (int i = 0; i < 12; i++) {
      ivec2 t = clamp(ivec2(texel_position + disc[i] * 2.0), ivec2(0), ivec2(resolution - 1));
      lit += (receiver <= shadow_linear_depth(s, shadow_map_depth(slot, t))) ? 1.0 : 0.0;
      taps += 1.0;
    }
    return lit / taps;
  }
  for (int y = -radius; y <= radius; y++) {
    for (int x = -radius; x <= radius; x++) {
      ivec2 t = clamp(centre + ivec2(x, y), ivec2(0), ivec2(resolution - 1));
      lit += (receiver <= shadow_linear_depth(s, shadow_map_depth(slot, t))) ? 1.0 : 0.0;
      taps += 1.0;
    }
  }
  return lit / taps;
}
