/* The World as the camera sees it (effects/world): each pixel's view ray through the sample's
 * projection, perspective or orthographic (one direction for every pixel, as EEVEE and Cycles draw an
 * orthographic camera's World), looked up in the World's map in world space. */

#include "depth_lib.glsl"
#include "world_map_lib.glsl"

void main()
{
  vec3 near_point = world_position(gl_FragCoord.xy, 0.0);
  vec3 far_point = world_position(gl_FragCoord.xy, 1.0);
  vec3 direction = far_point - near_point;
  ivec2 size = textureSize(world_background, 0);
  vec3 radiance = world_map_bilinear(world_background, ivec2(0), size, world_direction_uv(direction));
  out_color = vec4(clamp(radiance, vec3(0.0), vec3(1e30)), 1.0);
}
