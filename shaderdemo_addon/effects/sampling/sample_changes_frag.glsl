/* Where a later sample must be shaded again (render/sparse_samples.py): 1 where the first sample's
 * depth or colour is not smooth across this pixel, 0 where a later sample's colour is the first
 * sample's, shifted by the two samples' jitter, to within the bilinear error of a smooth image.
 * Depth: the second difference along x or y beyond SPARSE_DEPTH_RELATIVE of the first differences
 * (a plane's depth is affine in the screen, so only coverage edges and creases pass); colour: any
 * channel's second difference beyond SPARSE_COLOR_CURVATURE (shading edges, highlights, textures,
 * cel bands, shadow borders). The frame's border row and column always change (a jittered sample
 * sees past them). */
float depth_kink(float a, float b, float c)
{
  return float(abs(a + c - 2.0 * b) > SPARSE_DEPTH_RELATIVE * (abs(c - b) + abs(b - a)) + SPARSE_DEPTH_FLOOR);
}

float color_kink(vec4 a, vec4 b, vec4 c)
{
  vec4 curvature = abs(a + c - 2.0 * b);
  return float(max(max(curvature.r, curvature.g), max(curvature.b, curvature.a)) > SPARSE_COLOR_CURVATURE);
}

void main()
{
  ivec2 p = ivec2(gl_FragCoord.xy);
  ivec2 last = textureSize(depth, 0) - 1;
  if (any(lessThanEqual(p, ivec2(0))) || any(greaterThanEqual(p, last))) {
    out_color = vec4(1.0);
    return;
  }
  ivec2 dx = ivec2(1, 0), dy = ivec2(0, 1);
  float d = texelFetch(depth, p, 0).r;
  vec4 c = texelFetch(color, p, 0);
  float changes = max(depth_kink(texelFetch(depth, p - dx, 0).r, d, texelFetch(depth, p + dx, 0).r),
                      depth_kink(texelFetch(depth, p - dy, 0).r, d, texelFetch(depth, p + dy, 0).r));
  changes = max(changes, color_kink(texelFetch(color, p - dx, 0), c, texelFetch(color, p + dx, 0)));
  changes = max(changes, color_kink(texelFetch(color, p - dy, 0), c, texelFetch(color, p + dy, 0)));
  out_color = vec4(changes);
}
