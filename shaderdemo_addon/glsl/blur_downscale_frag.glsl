/* Box-filter `source` down by FACTOR (2 or 4, compile-time so the loops unroll): the
 * average of the FACTOR x FACTOR source texels under this texel (edges clamped). */
void main()
{
  ivec2 last = textureSize(source, 0) - 1;
  ivec2 corner = ivec2(gl_FragCoord.xy) * FACTOR;
  vec4 sum = vec4(0.0);
  for (int j = 0; j < FACTOR; j++) {
    for (int i = 0; i < FACTOR; i++) {
      sum += texelFetch(source, min(corner + ivec2(i, j), last), 0);
    }
  }
  out_color = sum / float(FACTOR * FACTOR);
}
