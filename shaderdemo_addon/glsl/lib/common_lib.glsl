/* Small helpers every stage may use. */

/* Unit vector, or `fallback` when v is zero, tiny or not finite. */
vec3 safe_normalize(vec3 v, vec3 fallback)
{
  float len2 = dot(v, v);
  /* NaN compares false, so a NaN vector also takes the fallback. */
  return (len2 > 1e-24 && len2 < 1e30) ? v * inversesqrt(len2) : fallback;
}

/* A stable per-pixel threshold in [0, 1) for dithers (interleaved gradient noise: neighbours far
 * apart in value): a Dithered material's alpha, a cascade band's choice. */
float pixel_hash(vec2 pixel)
{
  return fract(52.9829189 * fract(dot(pixel, vec2(0.06711056, 0.00583715))));
}
