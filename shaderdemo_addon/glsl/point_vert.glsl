/* One point at the origin: the smallest draw there is (gpu_context.resync_shader_bindings). */
void main()
{
  gl_Position = vec4(pos, 0.0, 1.0);
}
