/* Shared lighting functions. Mirrored in float64 by effects/lit/ and effects/local_lights/. */

#include "common_lib.glsl"
#include "shadow_lib.glsl"
#include "world_light_lib.glsl"

/* Light counts: compile-time when the frame's variant defines them (llvmpipe unrolls constant
 * loops and skips dead code: 2-6x faster measured), else read from the frame block. */
#ifdef SUN_COUNT
#  define SUNS_IN_FRAME SUN_COUNT
#else
#  define SUNS_IN_FRAME min(frame.counts.x, MAX_SUNS)
#endif
#ifdef LOCAL_LIGHT_COUNT
#  define LOCAL_LIGHTS_IN_FRAME LOCAL_LIGHT_COUNT
#else
#  define LOCAL_LIGHTS_IN_FRAME min(frame.counts.z, MAX_LOCAL_LIGHTS)
#endif

/* The render passes' view of the light (effects/render_passes): each light's diffuse and specular
 * by light group (LIGHT_GROUP_FIRST .. + LIGHT_GROUP_COUNT of this draw) and over every light, and
 * the diffuse light with and without the shadows (the Shadow pass). Compiled out otherwise. */
#ifdef LIGHT_GROUP_COUNT
vec3 group_diffuse[LIGHT_GROUP_COUNT];
vec3 group_specular[LIGHT_GROUP_COUNT];
#endif
vec3 pass_diffuse = vec3(0.0);  /* every light's and the ambient's */
vec3 pass_specular = vec3(0.0);
vec3 pass_shadowed = vec3(0.0);  /* the lights' diffuse (no ambient), with and without shadows */
vec3 pass_unshadowed = vec3(0.0);

void pass_lights_begin()
{
#ifdef LIGHT_GROUP_COUNT
  for (int k = 0; k < LIGHT_GROUP_COUNT; k++) {
    group_diffuse[k] = vec3(0.0);
    group_specular[k] = vec3(0.0);
  }
#endif
}

/* Light of one light group (`group` its index, -1 none) for the group passes. */
void pass_group_add(float group, vec3 diffuse, vec3 specular)
{
#ifdef LIGHT_GROUP_COUNT
  pass_diffuse += diffuse;
  pass_specular += specular;
  int k = int(floor(group + 0.5)) - LIGHT_GROUP_FIRST;
  if (group > -0.5 && k >= 0 && k < LIGHT_GROUP_COUNT) {
    group_diffuse[k] += diffuse;
    group_specular[k] += specular;
  }
#endif
}

/* One light's share: diffuse with its shadow, specular, diffuse without the shadow. */
void pass_light_add(float group, vec3 diffuse, vec3 specular, vec3 unshadowed)
{
  pass_group_add(group, diffuse, specular);
#ifdef WRITE_PASS_SHADOW
  pass_shadowed += diffuse;
  pass_unshadowed += unshadowed;
#endif
}

/* Light linking's receivers (scene/light_linking.py): 1 where the frame's sun i lights this object, else
 * 0. Its block's light_links holds 16 bits a component, exact in a float
 * (effects/lit). A factor, not a branch: llvmpipe runs both sides of a branch under a mask, and a
 * `continue` masked the rest of every light's loop body (measured: +14 % of the surface pass). */
float link_bit(float bits, int i)
{
  return float((uint(max(bits, 0.0) + 0.5) >> uint(i)) & 1u);
}
float sun_link(int i)
{
  return link_bit((i < 16) ? object_data.light_links.x : object_data.light_links.y, i & 15);
}

/* The spot and point lights that light this object and can reach it (scene/light_reach.py: linking's
 * receivers, range and cone): how many (compile-time in a frame's variant: llvmpipe unrolls the loop),
 * and the k-th's index in frame.local_lights: k itself when they are the frame's first lights (a constant
 * index), else (LOCAL_LIGHT_LIST) read 4 bits each, 4 to a component of local_light_list. A light that
 * does not reach the object is not in its loop at all. */
#ifdef LOCAL_LIGHT_COUNT
#  define LOCAL_LIGHTS_OF_OBJECT LOCAL_LIGHT_COUNT
#else
#  define LOCAL_LIGHTS_OF_OBJECT min(int(object_data.light_links.z + 0.5), LOCAL_LIGHTS_IN_FRAME)
#endif
int object_local_light(int k)
{
#if defined(LOCAL_LIGHT_LIST) || !defined(LOCAL_LIGHT_COUNT)
  uint indices = uint(max(object_data.local_light_list[k >> 2], 0.0) + 0.5);
  return int((indices >> uint(4 * (k & 3))) & 15u);
#else
  return k;
#endif
}

/* Sum over suns of max(N.L, 0) x colour (the original's additive Lambert), times the
 * fraction of each sun that its shadow map says reaches the point; the suns that light the object. */
vec3 sun_lambert(vec3 n, vec3 world_position)
{
  vec3 sum = vec3(0.0);
  for (int i = 0; i < SUNS_IN_FRAME; i++) {
    vec3 l = frame.suns[i].direction.xyz;
    float n_dot_l = max(dot(n, l), 0.0) * sun_link(i);
    if (n_dot_l > 0.0) {
      vec3 unshadowed = n_dot_l * frame.suns[i].color.rgb;
      vec3 lit = unshadowed * shadow_visibility(int(frame.suns[i].direction.w));
      sum += lit;
      pass_light_add(frame.suns[i].color.w, lit, vec3(0.0), unshadowed);
    }
  }
  return sum;
}

/* 1 - smoothstep(0, range, d), the original's smoothstep(range, 0, d) written so that
 * edge0 < edge1 as GLSL requires; range 0 lights nothing. */
float range_falloff(float d, float range)
{
  if (range <= 0.0) {
    return 0.0;
  }
  float t = clamp(d / range, 0.0, 1.0);
  return 1.0 - t * t * (3.0 - 2.0 * t);
}

/* Cone mask from 1 - cos of the angle off the axis (accurate for tiny cones, no acos). */
float spot_cone(float one_minus_cos, float one_minus_cos_half, float blend_width)
{
  if (blend_width <= 0.0) {
    return (one_minus_cos <= one_minus_cos_half) ? 1.0 : 0.0;
  }
  return smoothstep(0.0, 1.0, (one_minus_cos_half - one_minus_cos) / blend_width);
}

/* Distance attenuation of one local light at distance d. */
/* A Custom Distance's smooth end, so the light ends at its range without a step: (1 - (d / range)^4)^2,
 * 1 without one (range -1: compared with -0.5, denormals flush to 0), 0 at range 0. An area light's
 * diffuse takes it without the inverse square (its form factor is that). */
float range_window(float d, float range)
{
  if (range < -0.5) {
    return 1.0;
  }
  float x = clamp(d / max(range, 1e-30), 0.0, 1.0);
  float window = clamp(1.0 - x * x * x * x, 0.0, 1.0);
  return (range <= 0.0) ? 0.0 : window * window;
}

float local_attenuation(LocalLight light, float d)
{
  float range = light.params.x; /* -1: no custom distance (compare with -0.5: denormals flush to 0) */
  int falloff = int(light.params.y + 0.5);
  if (falloff == LIGHT_FALLOFF_ORIGINAL) {
    return (range < -0.5) ? 1.0 : range_falloff(d, range);
  }
  /* LIGHT_FALLOFF_INVERSE_SQUARE */
  float radius = light.position.w;
  return range_window(d, range) / max(d * d, radius * radius);
}

/* Direction towards the viewer at a world position. */
vec3 view_vector(vec3 world_position)
{
  vec3 towards = (frame.camera_position.w > 0.5) ? frame.camera_position.xyz - world_position :
                                                    frame.camera_position.xyz;
  return safe_normalize(towards, vec3(0.0, 0.0, 1.0));
}

/* Where spot or point light i is seen from a world position: the unit vector towards it, its N.L-free
 * radiance there (colour x cone x attenuation) with and without its shadow, and the
 * light's angular size (its Radius seen from there: a Principled highlight's source size). */
struct LocalLightAt {
  vec3 l;
  vec3 radiance;
  vec3 unshadowed;
  float angle; /* the sine of its angular radius */
};

LocalLightAt local_light_at(int i, vec3 world_position)
{
  LocalLight light = frame.local_lights[i];
  LocalLightAt at;
  vec3 to_light = light.position.xyz - world_position;
  float d = length(to_light);
  vec3 axis = light.direction.xyz;
  at.l = safe_normalize(to_light, -axis);
  /* 1 - cos(angle between -l and axis) = |(-l) - axis|^2 / 2, exact near 0. */
  vec3 chord = -at.l - axis;
  float cone = ((light.direction.w > 2.0) ? 1.0 :
                spot_cone(0.5 * dot(chord, chord), light.direction.w, light.color.w));
  at.unshadowed = light.color.rgb * (cone * local_attenuation(light, d));
  at.radiance = at.unshadowed * shadow_visibility(int(light.extra.x));
  at.angle = min(light.position.w / max(d, 1e-20), 1.0);
  return at;
}

#include "area_light_lib.glsl"

/* Diffuse (rgb sum, x each light's Diffuse factor) and specular (rgb sum, x its Specular factor) of
 * every spot and point light in the object's list and every area light that lights it. Every shading
 * model calls this first of its
 * light sums, so it also starts the render passes' sums. */
void local_lights(vec3 n, vec3 world_position, out vec3 diffuse, out vec3 specular)
{
  diffuse = vec3(0.0);
  specular = vec3(0.0);
  pass_lights_begin();
  area_lights_lambert(n, world_position, diffuse);
  const int count = LOCAL_LIGHTS_OF_OBJECT;
  if (count == 0) {
    return;
  }
  vec3 v = view_vector(world_position);
  for (int k = 0; k < count; k++) {
    int i = object_local_light(k);
    LocalLight light = frame.local_lights[i];
    LocalLightAt at = local_light_at(i, world_position);
    float n_dot_l = max(dot(n, at.l), 0.0);
    vec3 highlight = vec3(0.0);
    if (light.params.z > 0.0 && n_dot_l > 0.0) {
      vec3 h = safe_normalize(at.l + v, n);
      highlight = (light.params.z * light.extra.w) * pow(max(dot(n, h), 0.0), max(light.params.w, 1.0)) * at.radiance;
    }
    float lambert = n_dot_l * light.extra.z; /* x the Diffuse factor */
    diffuse += lambert * at.radiance;
    specular += highlight;
    pass_light_add(light.extra.y, lambert * at.radiance, highlight, lambert * at.unshadowed);
  }
}

/* The LIT model's light: saturate(ambient + diffuse), not saturated when HDR; and the specular. The
 * ambient is the World's diffuse light along n (world_light_lib.glsl). */
vec3 lit_light(vec3 n, vec3 world_position, out vec3 specular)
{
  compute_shadows(world_position, n);
  vec3 diffuse;
  local_lights(n, world_position, diffuse, specular);
  vec3 ambient = world_ambient(n);
  vec3 light = ambient + sun_lambert(n, world_position) + diffuse;
  pass_group_add(float(frame.counts.w), ambient, vec3(0.0));
  return (frame.counts.y != 0) ? clamp(light, 0.0, 1.0) : clamp(light, 0.0, 1e30);
}

/* The LIT model: base x light + specular, saturated again unless HDR. */
vec3 lit_color(vec3 light, vec3 specular, vec3 base)
{
  vec3 color = light * base + specular;
  return (frame.counts.y != 0) ? clamp(color, 0.0, 1.0) : clamp(color, 0.0, 1e30);
}
