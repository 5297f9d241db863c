/* Box-filter `source` down by FACTOR (2 or 4, compile-time so the loop unrolls): the average of
 * the FACTOR x FACTOR source texels under this texel. Each 2x2 block is one bilinear fetch at
 * its shared corner, where the four weights are exactly 1/4 (a quarter of the fetches: on
 * llvmpipe a pass costs about one whole-texel fetch's time per fetch, and a bilinear fetch
 * little more). Clamp-to-edge repeats the last row and column where a block overhangs. */
void main()
{
  vec2 inverse_size = 1.0 / vec2(textureSize(source, 0));
  vec2 corner = floor(gl_FragCoord.xy) * float(FACTOR);
  vec4 sum = vec4(0.0);
  for (int j = 0; j < FACTOR / 2; j++) {
    for (int i = 0; i < FACTOR / 2; i++) {
      sum += texture(source, (corner + vec2(2 * i + 1, 2 * j + 1)) * inverse_size);
    }
  }
  out_color = sum / float((FACTOR / 2) * (FACTOR / 2));
}
