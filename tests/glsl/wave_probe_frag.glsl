void main()
{
  out_position = vec4(probe_position, 1.0);
  out_normal = vec4(probe_normal, 1.0);
}
