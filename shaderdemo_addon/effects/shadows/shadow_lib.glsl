/* Shadow-map lookups, compared in GLSL (a SHADOW_2D sampler does not compare on llvmpipe).
 * Compiled in only when the frame has shadow maps: SHADOW_COUNT (1..MAX_SHADOWS) maps, each
 * read through its own sampler with a compile-time index (llvmpipe runs every branch, so a
 * run-time choice of sampler would read all four). A point outside a light's frustum is lit.
 *
 * A sun with cascades (bit i of SHADOW_CASCADED for slot i, compile-time) keeps them as tiles of
 * its one map. Its cascades share the sun's rotation (light_view), each only scaling and
 * offsetting light space, and a cascade's values are picked from constant-index reads by
 * selects: measured on llvmpipe, reading the UBO arrays with the per-pixel cascade index made
 * the lit pass 3x slower than a single map. */

#include "common_lib.glsl"

#ifdef SHADOW_COUNT
float shadow_visible[MAX_SHADOWS];
#endif

/* Window depth [0, 1] -> distance along the light's axis, in world units. */
float shadow_linear_depth(float near, float far, float perspective, float window_depth)
{
  if (perspective < 0.5) {
    return near + window_depth * (far - near);
  }
  /* n f / ((1 - w) f + w n): the usual 2nf / (f + n - ndc (f - n)) without its cancellation */
  return near * far / max((1.0 - window_depth) * far + window_depth * near, 1e-30);
}

/* Distance along the light's axis -> window depth: the inverse of shadow_linear_depth, so a
 * biased receiver is compared with the stored depths directly (no division per tap). */
float shadow_window_depth(float near, float far, float perspective, float linear_depth)
{
  if (perspective < 0.5) {
    return (linear_depth - near) / max(far - near, 1e-30);
  }
  return far * (linear_depth - near) / max(linear_depth * (far - near), 1e-30);
}

/* Which of a sun's cascades a point at this view distance belongs to. */
int shadow_cascade_index(ShadowData s, float view_distance)
{
  return int(view_distance > s.splits.x) + int(view_distance > s.splits.y) + int(view_distance > s.splits.z);
}

/* The view distance of a world point, as the cascades are split. */
float shadow_view_distance(ShadowData s, vec3 world_position)
{
  return dot(s.view.xyz, world_position) + s.view.w;
}

/* The cascade a point's shadow is read from (0..3; -1 beyond the last one: past every receiver the
 * camera sees). In a blend band at a cascade's far end, the next one for a share t of the pixels (t
 * rising across the band), a dither turned each render sample (frame.ambient.w), so the samples average
 * to the blend of the two with one lookup a pixel: llvmpipe runs both sides of a branch, so a blend of
 * two lookups cost every pixel the second one, band or not (docs/benchmarks.md, Sun cascades). A single
 * map (a spot's, or a sun's without cascades) is cascade 0. */
int shadow_cascade_choice(ShadowData s, vec3 world_position)
{
  if (s.info.y < 1.5) {
    return 0;
  }
  float distance = shadow_view_distance(s, world_position);
  int c = shadow_cascade_index(s, distance);
  if (distance > s.splits[c]) {
    return -1;
  }
#ifdef SHADOW_BLEND_BANDS /* compile-time: no band test where there are no bands */
  float band = s.blend[c]; /* 0 for the last cascade */
  if (band > 0.0 && distance > s.splits[c] - band) {
    float t = (distance - (s.splits[c] - band)) / band;
    c += (fract(pixel_hash(gl_FragCoord.xy) + frame.ambient.w) < t) ? 1 : 0;
  }
#endif
  return c;
}

#ifdef SHADOW_COUNT
/* The filter's comparisons of `receiver` (a window depth) around uv in a tile (xy: its first
 * texel, z: its side): 1 lit, 0 in shadow, between at filtered edges. SHADOW_FILTER (a
 * SHADOW_FILTER_* code, which Python defines: effects/shadows FILTER_CODES) is compile-time: only
 * the chosen filter's fetches are in the shader, and its loops unroll (a run-time choice made
 * llvmpipe run Poisson and PCF for every pixel). Taps stay in the tile. */
float shadow_compare(sampler2D map, vec2 uv, float receiver, vec4 tile)
{
  vec2 texel_position = tile.xy + uv * tile.z;
  ivec2 first = ivec2(tile.xy);
  ivec2 last = first + ivec2(int(tile.z) - 1);
  float lit = 0.0;
#  if SHADOW_FILTER == SHADOW_FILTER_POISSON
  const vec2 disc[12] = vec2[12](vec2(-0.326, -0.406), vec2(-0.840, -0.074), vec2(-0.696, 0.457),
                                 vec2(-0.203, 0.621), vec2(0.962, -0.195), vec2(0.473, -0.480),
                                 vec2(0.519, 0.767), vec2(0.185, -0.893), vec2(0.507, 0.064),
                                 vec2(0.896, 0.412), vec2(-0.322, -0.933), vec2(-0.792, -0.598));
  for (int i = 0; i < 12; i++) {
    ivec2 t = clamp(ivec2(texel_position + disc[i] * 2.0), first, last);
    lit += (receiver <= texelFetch(map, t, 0).r) ? 1.0 : 0.0;
  }
  return lit / 12.0;
#  else
#    if SHADOW_FILTER == SHADOW_FILTER_PCF5
  const int radius = 2;
#    elif SHADOW_FILTER == SHADOW_FILTER_PCF3
  const int radius = 1;
#    elif SHADOW_FILTER == SHADOW_FILTER_NONE
  const int radius = 0;
#    else
#      error SHADOW_FILTER is none of the SHADOW_FILTER codes
#    endif
  ivec2 centre = ivec2(texel_position);
  for (int y = -radius; y <= radius; y++) {
    for (int x = -radius; x <= radius; x++) {
      ivec2 t = clamp(centre + ivec2(x, y), first, last);
      lit += (receiver <= texelFetch(map, t, 0).r) ? 1.0 : 0.0;
    }
  }
  return lit / float((2 * radius + 1) * (2 * radius + 1));
#  endif
}

/* Soft shadows from the light's size (PCSS: percentage-closer soft shadows), compiled in for the slots
 * of SHADOW_SOFT (a bit per slot, compile-time: a scene without a light of size costs nothing). `size`
 * is the light's (depth[].w: a sun's tan(angle / 2), a spot's or point's radius); the penumbra of a
 * blocker at distance z_b over a receiver at z_r is, in texels of the receiver's map,
 *   orthographic (sun):  size (z_r - z_b) / texel_world
 *   perspective:         size (z_r - z_b) / z_b / (texel at unit distance x z_r)
 * (texel_world: depth[].z, times z_r in perspective). A blocker search
 * over the largest such disc (blockers at the near plane) averages the blockers' distances; the filter
 * then compares over a disc of the penumbra's radius. Where either is within the hard filter's reach,
 * or the search finds no blocker, the hard filter decides (a light of size 0, a receiver touching its
 * occluder: exactly the hard shadow). Both discs are capped at a share of the tile (SHADOW_SOFT_MAX_SHARE,
 * 128 texels of a 2048 one): a huge light or a sun's angle near 180 degrees is a wide but finite
 * penumbra. */
#define SHADOW_SOFT_SEARCH_TAPS 16
#define SHADOW_SOFT_FILTER_TAPS 32
#define SHADOW_SOFT_MAX_SHARE 0.0625

/* Point i of n on a Vogel (golden-angle) disc of radius 1: even cover for any n. */
vec2 shadow_disc(int i, int n)
{
  float r = sqrt((float(i) + 0.5) / float(n));
  float a = float(i) * 2.39996323;
  return r * vec2(cos(a), sin(a));
}

/* The penumbra's radius in texels for a blocker at linear distance z_b (0 for one past the receiver),
 * in a tile of `side` texels. */
float shadow_penumbra_texels(float scale, float perspective, float z_r, float z_b, float side)
{
  float spread = scale * max(z_r - z_b, 0.0) / ((perspective > 0.5) ? max(z_b, 1e-30) : 1.0);
  return min(spread, side * SHADOW_SOFT_MAX_SHARE); /* NaN fails the callers' > tests: the hard filter */
}

float shadow_soft_compare(sampler2D map, vec2 uv, float receiver, vec4 tile, vec4 depth, float perspective,
                          float tan_theta)
{
  float hard = float(SHADOW_FILTER == SHADOW_FILTER_PCF5 || SHADOW_FILTER == SHADOW_FILTER_POISSON ? 2 :
                     (SHADOW_FILTER == SHADOW_FILTER_PCF3 ? 1 : 0));
  float near = depth.x, far = depth.y;
  float z_r = shadow_linear_depth(near, far, perspective, receiver);
  float texel_world = depth.z * ((perspective > 0.5) ? z_r : 1.0); /* a texel's width at the receiver */
  float scale = depth.w / max(texel_world, 1e-30);
  float search = shadow_penumbra_texels(scale, perspective, z_r, near, tile.z);
  if (!(search > hard + 0.5)) {
    return shadow_compare(map, uv, receiver, tile);
  }
  vec2 texel_position = tile.xy + uv * tile.z;
  ivec2 first = ivec2(tile.xy);
  ivec2 last = first + ivec2(int(tile.z) - 1);
  /* a slanted receiver drops across a wide disc: compare it lower by its slope over the disc */
  float slope = min(tan_theta, 2.0) * texel_world;
  float searched = shadow_window_depth(near, far, perspective, z_r - slope * search);
  float blockers = 0.0, blocker_depth = 0.0;
  for (int i = 0; i < SHADOW_SOFT_SEARCH_TAPS; i++) {
    ivec2 t = clamp(ivec2(texel_position + shadow_disc(i, SHADOW_SOFT_SEARCH_TAPS) * search), first, last);
    float stored = texelFetch(map, t, 0).r;
    if (stored < searched) {
      blockers += 1.0;
      blocker_depth += shadow_linear_depth(near, far, perspective, stored);
    }
  }
  float radius = (blockers > 0.5) ? shadow_penumbra_texels(scale, perspective, z_r, blocker_depth / blockers, tile.z) :
                                    0.0;
  if (!(radius > hard + 0.5)) {
    return shadow_compare(map, uv, receiver, tile);
  }
  float compared = shadow_window_depth(near, far, perspective, z_r - slope * radius);
  float lit = 0.0;
  for (int i = 0; i < SHADOW_SOFT_FILTER_TAPS; i++) {
    ivec2 t = clamp(ivec2(texel_position + shadow_disc(i, SHADOW_SOFT_FILTER_TAPS) * radius), first, last);
    lit += (compared <= texelFetch(map, t, 0).r) ? 1.0 : 0.0;
  }
  return lit / float(SHADOW_SOFT_FILTER_TAPS);
}

/* A single map (a spot's perspective one, or a sun's without cascades): its matrix and tile 0. The
 * biases are in its texels (at unit distance for a spot: scaled by the distance). */
float shadow_single_lookup(sampler2D map, ShadowData s, vec3 world_position, vec3 normal, float sin_theta,
                           float tan_theta, bool soft)
{
  float perspective = s.info.x;
  vec4 probe = s.light_view_projection * vec4(world_position, 1.0);
  float texel_world = s.depth[0].z * ((perspective > 0.5) ? max(probe.w, 0.0) : 1.0);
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
  float near = s.depth[0].x, far = s.depth[0].y;
  float receiver = shadow_window_depth(
      near, far, perspective,
      shadow_linear_depth(near, far, perspective, window_depth) - (s.bias.x + s.bias.y * tan_theta) * texel_world);
  if (soft) {
    return shadow_soft_compare(map, uv, receiver, s.tile[0], s.depth[0], perspective, tan_theta);
  }
  return shadow_compare(map, uv, receiver, s.tile[0]);
}

/* A point light's map: six 90-degree faces as tiles, 3 columns x 2 rows (effects/shadows/point_faces.py).
 * The face is the dominant axis a of the point's offset d from the light (2a, or 2a + 1 when d_a < 0),
 * read at (d_(a+1), d_(a+2)) / |d_a|; the distance along that axis is the face's depth. Biases are in
 * texels at that distance (depth[0].z: a texel at unit distance). */
float shadow_cube_lookup(sampler2D map, ShadowData s, vec3 world_position, vec3 normal, float sin_theta,
                         float tan_theta, bool soft)
{
  float side = s.tile[0].z;
  vec3 offset = world_position - s.light.xyz;
  float distance = max(max(abs(offset.x), abs(offset.y)), abs(offset.z));
  /* normal offset: look the point up a little off the surface, more at grazing angles */
  vec3 d = offset + normal * (s.bias.z * s.depth[0].z * distance * sin_theta);
  vec3 a = abs(d);
  int axis = (a.x >= a.y && a.x >= a.z) ? 0 : ((a.y >= a.z) ? 1 : 2);
  float major = (axis == 0) ? a.x : ((axis == 1) ? a.y : a.z);
  float far = s.depth[0].y;
  if (major <= 1e-30 || major > far) {
    return 1.0; /* at the light, or past every receiver */
  }
  float along = (axis == 0) ? d.x : ((axis == 1) ? d.y : d.z);
  vec2 across = (axis == 0) ? d.yz : ((axis == 1) ? d.zx : d.xy);
  int face = 2 * axis + ((along < 0.0) ? 1 : 0);
  vec2 uv = clamp(across / major * 0.5 + 0.5, 0.0, 1.0);
  vec4 tile = vec4(float(face % 3) * side, float(face / 3) * side, side, 0.0);
  float near = s.depth[0].x;
  float texel_world = s.depth[0].z * major;
  float receiver = shadow_window_depth(near, far, 1.0, major - (s.bias.x + s.bias.y * tan_theta) * texel_world);
  if (soft) {
    return shadow_soft_compare(map, uv, receiver, tile, s.depth[0], 1.0, tan_theta);
  }
  return shadow_compare(map, uv, receiver, tile);
}

/* One cascade of a sun: light space (the sun's rotation) scaled and offset into its clip space.
 * Its values are selected from constant-index reads (see the top of this file). */
float shadow_cascade_lookup(sampler2D map, ShadowData s, int c, vec3 light_position, vec3 light_normal,
                            float sin_theta, float tan_theta, bool soft)
{
  vec4 scale = s.cascade_scale[0], offset = s.cascade_offset[0], depth = s.depth[0], tile = s.tile[0];
  if (c >= 1) {
    scale = s.cascade_scale[1], offset = s.cascade_offset[1], depth = s.depth[1], tile = s.tile[1];
  }
  if (c >= 2) {
    scale = s.cascade_scale[2], offset = s.cascade_offset[2], depth = s.depth[2], tile = s.tile[2];
  }
  if (c >= 3) {
    scale = s.cascade_scale[3], offset = s.cascade_offset[3], depth = s.depth[3], tile = s.tile[3];
  }
  float texel_world = depth.z;
  vec3 ndc = (light_position + light_normal * (s.bias.z * texel_world * sin_theta)) * scale.xyz + offset.xyz;
  vec2 uv = ndc.xy * 0.5 + 0.5;
  float window_depth = ndc.z * 0.5 + 0.5;
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || window_depth > 1.0 || window_depth < 0.0) {
    return 1.0;
  }
  /* orthographic: window depth is linear in distance, so the bias is a plain offset */
  float receiver = window_depth - (s.bias.x + s.bias.y * tan_theta) * texel_world / max(depth.y - depth.x, 1e-30);
  if (soft) {
    return shadow_soft_compare(map, uv, receiver, tile, depth, 0.0, tan_theta);
  }
  return shadow_compare(map, uv, receiver, tile);
}

/* 1 where the light reaches world_position, 0 in shadow, in between at filtered edges. */
float shadow_map_visibility(sampler2D map, ShadowData s, vec3 world_position, vec3 normal, bool cascaded, bool cube,
                            bool soft)
{
  vec3 to_light = (s.light.w > 0.5) ? safe_normalize(s.light.xyz - world_position, normal) : s.light.xyz;
  float cos_theta = clamp(dot(normal, to_light), 0.0, 1.0);
  if (cos_theta <= 0.0) {
    return 1.0; /* facing away: the light adds nothing anyway */
  }
  float sin_theta = sqrt(max(1.0 - cos_theta * cos_theta, 0.0));
  float tan_theta = min(sin_theta / max(cos_theta, 1e-3), 10.0);
  if (cube) {
    return shadow_cube_lookup(map, s, world_position, normal, sin_theta, tan_theta, soft);
  }
  if (!cascaded) {
    return shadow_single_lookup(map, s, world_position, normal, sin_theta, tan_theta, soft);
  }
  int c = shadow_cascade_choice(s, world_position); /* in a blend band, dithered into the next one */
  if (c < 0) {
    return 1.0; /* beyond the last cascade: past every receiver the camera sees */
  }
  vec3 light_position = mat3(s.light_view) * world_position + s.light_view[3].xyz;
  vec3 light_normal = mat3(s.light_view) * normal;
  return shadow_cascade_lookup(map, s, c, light_position, light_normal, sin_theta, tan_theta, soft);
}
#endif

#ifdef WRITE_CASCADE
/* The pass inspector's cascade view: the shaded value as grey, tinted by the cascade the first sun's map
 * is read from (red, green, blue, yellow; white: no cascade covers the point): the inspector draws one
 * sample, so a band shows its dither. */
vec3 shadow_cascade_tint(vec3 world_position, vec3 shaded)
{
  int c = shadow_cascade_choice(frame.shadows[SHADOW_CASCADE_SLOT], world_position);
  vec3 tint = (c == 0) ? vec3(1.0, 0.25, 0.2) :
              (c == 1) ? vec3(0.25, 0.9, 0.25) :
              (c == 2) ? vec3(0.25, 0.45, 1.0) : (c == 3) ? vec3(1.0, 0.85, 0.2) : vec3(1.0);
  float grey = clamp(dot(shaded, vec3(0.2126, 0.7152, 0.0722)), 0.0, 1.0);
  return tint * (0.25 + 0.75 * grey);
}
#endif

#ifndef SHADOW_CUBE
#  define SHADOW_CUBE 0 /* bit i: slot i is a point light's six faces (compile-time, as SHADOW_CASCADED) */
#endif
#ifndef SHADOW_CASCADED
#  define SHADOW_CASCADED 0
#endif
#ifndef SHADOW_SOFT
#  define SHADOW_SOFT 0 /* bit i: slot i's light has a size (soft shadows), compile-time */
#endif

/* Slot i's visibility, its sampler and paths chosen at compile time. */
#define SHADOW_SLOT(i) \
  shadow_visible[i] = shadow_map_visibility(shadow_map_##i, frame.shadows[i], world_position, normal, \
                                            (SHADOW_CASCADED & (1 << i)) != 0, (SHADOW_CUBE & (1 << i)) != 0, \
                                            (SHADOW_SOFT & (1 << i)) != 0)

/* Fill shadow_visible[] for this point: once per pixel, before the light loops. */
void compute_shadows(vec3 world_position, vec3 normal)
{
#ifdef SHADOW_COUNT
  for (int i = 0; i < MAX_SHADOWS; i++) {
    shadow_visible[i] = 1.0;
  }
  if (object_data.shadow_receiver.x > 0.5) { /* effects/shadows: OBJECT_DATA */
    SHADOW_SLOT(0);
#  if SHADOW_COUNT > 1
    SHADOW_SLOT(1);
#  endif
#  if SHADOW_COUNT > 2
    SHADOW_SLOT(2);
#  endif
#  if SHADOW_COUNT > 3
    SHADOW_SLOT(3);
#  endif
#  if SHADOW_COUNT > 4
    SHADOW_SLOT(4);
#  endif
#  if SHADOW_COUNT > 5
    SHADOW_SLOT(5);
#  endif
#  if SHADOW_COUNT > 6
    SHADOW_SLOT(6);
#  endif
#  if SHADOW_COUNT > 7
    SHADOW_SLOT(7);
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
