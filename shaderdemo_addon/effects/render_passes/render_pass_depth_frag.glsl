/* The render passes made from the scene's depth (effects/render_passes): out_depth_position =
 * (world position, Z) with Z the distance in front of the camera along its axis (Blender's Depth;
 * 1e10 and position 0 where nothing was drawn); out_mist_environment = (the World where nothing was
 * drawn, else 0; Mist). Mist, as Cycles and EEVEE: t = (distance - start) / depth in [0, 1] to the
 * power of the falloff (2 quadratic, 1 linear, 0.5 inverse quadratic), the distance from the camera
 * (along its axis for an orthographic one), 1 where nothing was drawn. Positions by depth_lib.glsl
 * with this sample's (jittered) projection. Tested against the analytic values of planes
 * (tests/test_render_passes.py). */
#include "depth_lib.glsl"

void main()
{
  float window_depth = texelFetch(depth_texture, ivec2(gl_FragCoord.xy), 0).r;
  if (window_depth >= 1.0) {
    out_depth_position = vec4(0.0, 0.0, 0.0, 1.0e10);
    out_mist_environment = vec4(pass_data.environment.rgb, 1.0);
    return;
  }
  vec3 view = view_position(gl_FragCoord.xy, window_depth);
  float z = -view.z;
  float distance = (pass_data.mist.w > 0.5) ? length(view) : z;
  vec4 mist = pass_data.mist;
  float t = (mist.y > 0.0) ? clamp((distance - mist.x) / mist.y, 0.0, 1.0) : (distance >= mist.x ? 1.0 : 0.0);
  out_depth_position = vec4(world_from_view(view), z);
  out_mist_environment = vec4(0.0, 0.0, 0.0, pow(t, mist.z));
}
