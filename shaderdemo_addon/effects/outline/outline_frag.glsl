void main()
{
  out_color = vec4(outline_color.rgb, 1.0);
}
