/* A texel of `source` times `scale`: one sample into the accumulation (blended by the caller:
 * written, or added with ADDITIVE_PREMULT), the accumulation divided by its weight, or an
 * accumulated overlay composited over the frame (ALPHA_PREMULT). render/sampling.py. */
void main()
{
  out_color = texelFetch(source, ivec2(gl_FragCoord.xy), 0) * scale;
}
