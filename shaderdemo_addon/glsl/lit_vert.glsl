/* Object space -> world -> clip; normals by the inverse-transpose. */
void main()
{
  vec4 world = object_data.model * vec4(pos, 1.0);
  v_world_position = world.xyz;
  v_normal = mat3(object_data.normal_matrix) * nor;
  v_uv = uv;
  gl_Position = frame.view_projection * world;
}
