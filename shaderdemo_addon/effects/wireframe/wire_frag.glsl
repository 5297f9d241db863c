void main()
{
  out_color = vec4(wire_color.rgb, 1.0);
}
