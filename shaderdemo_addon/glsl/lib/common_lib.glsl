/* Small helpers every stage may use. */

/* Unit vector, or `fallback` when v is zero, tiny or not finite. */
vec3 safe_normalize(vec3 v, vec3 fallback)
{
  float len2 = dot(v, v);
  /* NaN compares false, so a NaN vector also takes the fallback. */
  return (len2 > 1e-24 && len2 < 1e30) ? v * inversesqrt(len2) : fallback;
}
