/* Box-filter `source` down by `factor` (1, 2 or 4) with (factor / 2)^2 bilinear fetches,
 * each the exact average of a 2x2 block of source texels. */
void main()
{
  vec2 source_size = vec2(textureSize(source, 0));
  vec2 centre = gl_FragCoord.xy * float(factor); /* in source texels */
  if (factor <= 1) {
    out_color = texture(source, centre / source_size);
    return;
  }
  int fetches = factor / 2;
  vec4 sum = vec4(0.0);
  for (int j = 0; j < fetches; j++) {
    for (int i = 0; i < fetches; i++) {
      vec2 offset = vec2(2 * i - fetches + 1, 2 * j - fetches + 1);
      sum += texture(source, (centre + offset) / source_size);
    }
  }
  out_color = sum / float(fetches * fetches);
}
