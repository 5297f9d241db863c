/* View depth from the scene's depth target: the distance in front of the camera along its axis
 * (what Blender's Z pass holds), from a window depth in [0, 1], for perspective and orthographic
 * projections. Needs the push constants inverse_projection_z and inverse_projection_w (rows 2 and
 * 3 of inverse(projection)), which draw/view_depth.py declares and binds. */
float view_depth(float window_depth)
{
  float ndc = window_depth * 2.0 - 1.0;
  /* z and w of inverse(projection) x (x, y, ndc, 1); x and y drop out of z/w for our projections. */
  float z = inverse_projection_z.z * ndc + inverse_projection_z.w;
  float w = inverse_projection_w.z * ndc + inverse_projection_w.w;
  return abs(w) > 1e-30 ? -z / w : 0.0;
}
