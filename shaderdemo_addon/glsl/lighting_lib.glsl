/* Shared lighting functions. Mirrored in float64 by effects/directional.py. */

/* Unit vector, or `fallback` when v is zero, tiny or not finite. */
vec3 safe_normalize(vec3 v, vec3 fallback)
{
  float len2 = dot(v, v);
  /* NaN compares false, so a NaN vector also takes the fallback. */
  return (len2 > 1e-24 && len2 < 1e30) ? v * inversesqrt(len2) : fallback;
}

/* Sum over suns of max(N.L, 0) x colour (the original's additive Lambert). */
vec3 sun_lambert(vec3 n)
{
  vec3 sum = vec3(0.0);
  int count = min(frame.counts.x, MAX_SUNS);
  for (int i = 0; i < count; i++) {
    sum += max(dot(n, frame.suns[i].direction.xyz), 0.0) * frame.suns[i].color.rgb;
  }
  return sum;
}

/* Ambient + lights, saturated to [0, 1] unless the scene asks for HDR. */
vec3 light_intensity(vec3 n)
{
  vec3 light = frame.ambient.rgb + sun_lambert(n);
  return (frame.counts.y != 0) ? clamp(light, 0.0, 1.0) : clamp(light, 0.0, 1e30);
}
