/* The World's radiance for specular (scene/world_maps.py builds the atlas and mirrors each function
 * in float64: radiance_reference). A shader that includes this declares the FLOAT_2D sampler
 * `world_radiance_atlas` (effects/world: bind_world_radiance binds it). */

#include "world_map_lib.glsl"

#define WORLD_LEVELS 6         /* roughness 0, 0.2, ..., 1 */
#define WORLD_LEVEL0_WIDTH 256 /* level 0: the World clamped to its Sun Threshold, 256 x 128 */
#define WORLD_LEVEL_WIDTH 64   /* levels 1..: GGX-prefiltered, 64 x 32 each, in a row above level 0 */

ivec2 world_level_origin(int level)
{
  return (level == 0) ? ivec2(0) : ivec2((level - 1) * WORLD_LEVEL_WIDTH, WORLD_LEVEL0_WIDTH / 2);
}

ivec2 world_level_size(int level)
{
  int width = (level == 0) ? WORLD_LEVEL0_WIDTH : WORLD_LEVEL_WIDTH;
  return ivec2(width, width / 2);
}

/* The World's radiance seen along `direction` (world space) by a GGX lobe of `roughness` (0 sharp,
 * 1 the roughest; alpha = roughness^2), without the sun EEVEE takes out of it (a light of its own). */
vec3 world_radiance(vec3 direction, float roughness)
{
  vec2 uv = world_direction_uv(direction);
  float lod = ((roughness > 0.0) ? min(roughness, 1.0) : 0.0) * float(WORLD_LEVELS - 1); /* NaN: 0 */
  int low = clamp(int(floor(lod)), 0, WORLD_LEVELS - 1);
  int high = min(low + 1, WORLD_LEVELS - 1);
  vec3 a = world_map_bilinear(world_radiance_atlas, world_level_origin(low), world_level_size(low), uv);
  vec3 b = world_map_bilinear(world_radiance_atlas, world_level_origin(high), world_level_size(high), uv);
  return mix(a, b, lod - float(low));
}
