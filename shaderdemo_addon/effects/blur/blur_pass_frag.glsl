/* One separable Gaussian pass along `blur.direction`: weights from the CPU, summing to 1.
 *
 * Whole-texel taps (default): a centre fetch plus symmetric pairs at blur.taps[i].x texels with
 * weight blur.taps[i].y, texelFetch with the edge clamped by hand (much cheaper than a filtered
 * fetch on llvmpipe).
 *
 * QUAD_SHARED (whole-texel taps, AXIS_Y for the vertical pass): the two pixels of a 2x2 quad
 * along the axis need the same 2R + 2 texels, so each fetches only R + 1 of them (offsets
 * k = -R, -R + 2, ..., R; the second pixel of the pair mirrored, -k) instead of 2R + 1, and hands
 * its partner the partial sum those make towards the partner's result through the quad
 * derivative. blur.taps[j] holds, for k = 2j - R: x = w(k) for this pixel, y = w(k - 1) for the
 * partner; the kernel is symmetric, so the mirrored pixel uses the same rows. Rounding is
 * relative to the brightest texel of the pair's window (one texel wider than a pixel's own).
 * It needs fine derivatives: effects/blur/__init__.py checks them against the per-pixel pass on
 * first use.
 *
 * LINEAR_SAMPLING: offsets fall between texels and one bilinear fetch takes two taps (half the
 * fetches; the win on GPUs with hardware filtering). */
#ifdef BLUR_ENTRIES
#  define TAP_COUNT BLUR_ENTRIES /* compile-time: the loop unrolls (3x faster on llvmpipe) */
#else
#  define TAP_COUNT min(blur.count.x, MAX_BLUR_TAPS)
#endif

void main()
{
#if defined(LINEAR_SAMPLING)
  vec2 size = vec2(textureSize(source, 0));
  vec2 uv = gl_FragCoord.xy / size;
  vec2 step = blur.direction.xy / size;
  vec4 sum = blur.taps[0].y * texture(source, uv);
  for (int i = 1; i < TAP_COUNT; i++) {
    vec2 offset = blur.taps[i].x * step;
    sum += blur.taps[i].y * (texture(source, uv + offset) + texture(source, uv - offset));
  }
  out_color = sum;
#elif defined(QUAD_SHARED)
#  ifdef AXIS_Y
#    define AXIS 1
#    define PAIR_DIFFERENCE dFdy /* second pixel's value - first pixel's */
#  else
#    define AXIS 0
#    define PAIR_DIFFERENCE dFdx
#  endif
  ivec2 texel = ivec2(gl_FragCoord.xy);
  int last_along = textureSize(source, 0)[AXIS] - 1;
  int side = 1 - 2 * (texel[AXIS] & 1); /* +1: the first pixel of its pair, -1: the second (mirrored) */
  vec4 own = vec4(0.0), for_partner = vec4(0.0);
  for (int j = 0; j < TAP_COUNT; j++) {
    ivec2 at = texel;
    at[AXIS] = clamp(texel[AXIS] + side * (2 * j - (TAP_COUNT - 1)), 0, last_along);
    vec4 value = texelFetch(source, at, 0);
    own += blur.taps[j].x * value;
    for_partner += blur.taps[j].y * value;
  }
  out_color = own + for_partner + float(side) * PAIR_DIFFERENCE(for_partner); /* + the partner's for us */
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
  out_color = sum;
#endif
}
