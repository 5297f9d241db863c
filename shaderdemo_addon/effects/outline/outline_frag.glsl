void main()
{
  out_color = vec4(outline_color.rgb, 1.0);
#ifdef WRITE_PASS_OUTLINE
  out_outline = out_color; /* the Outline render pass: the hull alone, where it is drawn */
#endif
}
