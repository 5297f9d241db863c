/* Equirectangular World maps (effects/world; mirrored in float64 by scene/world_maps.py:
 * direction_to_uv, sample_bilinear): Blender's mapping, wrapping in u and clamping in v by hand
 * (Blender's samplers clamp in both). */

#define WORLD_INV_TAU 0.15915494309189535
#define WORLD_INV_PI 0.3183098861837907

/* Equirectangular uv of a direction of any length (zero: the map's centre). */
vec2 world_direction_uv(vec3 d)
{
  float flat_length = length(d.xy);
  float u = (flat_length > 0.0) ? 0.5 - atan(d.y, d.x) * WORLD_INV_TAU : 0.5;
  float v = (flat_length > 0.0 || d.z != 0.0) ? 0.5 + atan(d.z, flat_length) * WORLD_INV_PI : 0.5;
  /* A direction that is not finite (NaN compares false): the map's centre. */
  return vec2((abs(u) < 2.0) ? u : 0.5, (abs(v) < 2.0) ? v : 0.5);
}

vec3 world_map_texel(sampler2D map, ivec2 origin, ivec2 size, ivec2 t)
{
  t.x = ((t.x % size.x) + size.x) % size.x;
  t.y = clamp(t.y, 0, size.y - 1);
  return texelFetch(map, origin + t, 0).rgb;
}

/* Bilinear lookup of the map at `origin`, `size` texels in the texture `map`. */
vec3 world_map_bilinear(sampler2D map, ivec2 origin, ivec2 size, vec2 uv)
{
  vec2 p = clamp(uv, vec2(-1.0), vec2(2.0)) * vec2(size) - 0.5;
  vec2 base = floor(p);
  vec2 w = p - base;
  ivec2 i = ivec2(base);
  vec3 a = mix(world_map_texel(map, origin, size, i), world_map_texel(map, origin, size, i + ivec2(1, 0)), w.x);
  vec3 b = mix(world_map_texel(map, origin, size, i + ivec2(0, 1)),
               world_map_texel(map, origin, size, i + ivec2(1, 1)), w.x);
  return mix(a, b, w.y);
}
