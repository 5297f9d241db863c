/* Probe of depth_lib.glsl (tests/test_depth_reconstruction.py): at each pixel of the depth texture,
 * moved by pixel_shift (to reach the border and past it), out_view = (view_position, the window depth
 * read) and out_world = (world_position, view_depth). */
#include "depth_lib.glsl"

void main()
{
  float window_depth = texelFetch(depth_texture, ivec2(gl_FragCoord.xy), 0).r;
  vec2 pixel = gl_FragCoord.xy + pixel_shift;
  out_view = vec4(view_position(pixel, window_depth), window_depth);
  out_world = vec4(world_position(pixel, window_depth), view_depth(window_depth));
}
