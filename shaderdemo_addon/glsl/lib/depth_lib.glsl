/* Positions from the scene's depth target, for full-screen passes: view depth, view-space and
 * world-space position of a pixel, for perspective and orthographic cameras (lens shift included),
 * with the projection the depth target was drawn with (a jittered sample's in a frame of several).
 * Needs the DepthData block `depth_data` (depth_data.glsl), which draw/depth_reconstruction.py
 * declares (depth_block) and binds from the frame context (bind_depth); float64 mirrors of each
 * function are there too (view_depth_reference, view_position_reference, world_position_reference).
 *
 * pixel: framebuffer coordinates in the depth target (gl_FragCoord.xy; texel t's centre is t + 0.5;
 * uv * depth_data.size.xy). window_depth: the target's value in [0, 1]; 1 (nothing drawn) gives the
 * far clip plane's point. Every result is finite for any depth in [0, 1] and any pixel: the view
 * depth is held to [clip start, clip end]. For the projections a camera makes: clip z and w depend
 * on view z alone. */

/* NDC x and y of a pixel of the depth target. */
vec2 depth_ndc(vec2 pixel)
{
  return pixel * depth_data.size.zw * 2.0 - 1.0;
}

/* The distance in front of the camera along its axis (what Blender's Z pass holds). */
float view_depth(float window_depth)
{
  float ndc = window_depth * 2.0 - 1.0;
  vec4 p = depth_data.projection_zw;
  /* ndc = (P22 z + P23) / (P32 z + P33) at view z = -depth, solved for the depth; the denominator is
   * positive in front of the camera (perspective: -(ndc + P22), exact in float32 near the far plane) */
  float numerator = ndc * p.w - p.y;
  float denominator = ndc * p.z - p.x;
  return clamp(numerator / max(denominator, 1e-30), depth_data.depth_range.x, depth_data.depth_range.y);
}

/* The view-space point (the camera looks down -z) of a pixel at a window depth. */
vec3 view_position(vec2 pixel, float window_depth)
{
  float z = -view_depth(window_depth);
  float w = depth_data.projection_zw.z * z + depth_data.projection_zw.w; /* clip w */
  /* clip x, y = [[P00, P01], [P10, P11]] (x, y) + (P02, P12) z + (P03, P13), and clip = ndc w */
  vec2 xy_part = depth_ndc(pixel) * w - vec2(depth_data.projection_x.z, depth_data.projection_y.z) * z -
                 vec2(depth_data.projection_x.w, depth_data.projection_y.w);
  vec4 m = depth_data.inverse_xy;
  return vec3(m.x * xy_part.x + m.y * xy_part.y, m.z * xy_part.x + m.w * xy_part.y, z);
}

/* A view-space point in the world. */
vec3 world_from_view(vec3 view)
{
  vec4 point = vec4(view, 1.0);
  return vec3(dot(depth_data.view_to_world[0], point), dot(depth_data.view_to_world[1], point),
              dot(depth_data.view_to_world[2], point));
}

/* The world-space point of a pixel at a window depth. */
vec3 world_position(vec2 pixel, float window_depth)
{
  return world_from_view(view_position(pixel, window_depth));
}
