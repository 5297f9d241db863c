/* One separable Gaussian pass along `blur.direction`: a centre fetch plus symmetric pairs at
 * blur.taps[i].x texels with weight blur.taps[i].y (weights from the CPU, summing to 1).
 * With linear sampling the offsets fall between texels and one bilinear fetch takes two taps. */
void main()
{
  vec2 size = vec2(textureSize(source, 0));
  vec2 uv = gl_FragCoord.xy / size;
  vec2 step = blur.direction.xy / size;
  vec4 sum = blur.taps[0].y * texture(source, uv);
  int count = min(blur.count.x, MAX_BLUR_TAPS);
  for (int i = 1; i < count; i++) {
    vec2 offset = blur.taps[i].x * step;
    sum += blur.taps[i].y * (texture(source, uv + offset) + texture(source, uv - offset));
  }
  out_color = sum;
}
