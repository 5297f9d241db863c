/* A plain copy: the fill-rate floor a full-screen pass cannot beat. */
void main()
{
  out_color = texelFetch(source, ivec2(gl_FragCoord.xy), 0);
}
