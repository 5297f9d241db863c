/* One separable Gaussian pass along `blur.direction`: a centre fetch plus symmetric pairs at
 * blur.taps[i].x texels with weight blur.taps[i].y (weights from the CPU, summing to 1).
 *
 * LINEAR_SAMPLING: offsets fall between texels and one bilinear fetch takes two taps (half
 * the fetches; the win on GPUs with hardware filtering). Otherwise whole-texel texelFetch
 * with the edge clamped by hand, which is much cheaper than a filtered fetch on llvmpipe. */
#ifdef BLUR_ENTRIES
#  define TAP_COUNT BLUR_ENTRIES /* compile-time: the loop unrolls (3x faster on llvmpipe) */
#else
#  define TAP_COUNT min(blur.count.x, MAX_BLUR_TAPS)
#endif

void main()
{
#ifdef LINEAR_SAMPLING
  vec2 size = vec2(textureSize(source, 0));
  vec2 uv = gl_FragCoord.xy / size;
  vec2 step = blur.direction.xy / size;
  vec4 sum = blur.taps[0].y * texture(source, uv);
  for (int i = 1; i < TAP_COUNT; i++) {
    vec2 offset = blur.taps[i].x * step;
    sum += blur.taps[i].y * (texture(source, uv + offset) + texture(source, uv - offset));
  }
#else
  ivec2 last = textureSize(source, 0) - 1;
  ivec2 texel = ivec2(gl_FragCoord.xy);
  ivec2 step = ivec2(blur.direction.xy);
  vec4 sum = blur.taps[0].y * texelFetch(source, texel, 0);
  for (int i = 1; i < TAP_COUNT; i++) {
    ivec2 offset = step * i;
    sum += blur.taps[i].y * (texelFetch(source, clamp(texel + offset, ivec2(0), last), 0) +
                             texelFetch(source, clamp(texel - offset, ivec2(0), last), 0));
  }
#endif
  out_color = sum;
}
