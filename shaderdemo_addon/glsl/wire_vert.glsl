/* Edges of the mesh, pulled slightly towards the camera so they win the depth test. */
void main()
{
  vec4 world = object_data.model * vec4(pos, 1.0);
  gl_Position = frame.view_projection * world;
  gl_Position.z -= depth_bias * gl_Position.w;
}
