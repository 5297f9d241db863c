/* Cel bands (push constants cel_band_count, cel_thresholds[], cel_factors[]): thresholds sorted
 * from high to low; an intensity exactly at a threshold falls in the band below (`>`). Mirrored by
 * effects/cel/__init__.py: cel_reference. */

/* The band an intensity falls in by the hard rule: 0 the brightest .. count - 1 (the Cel Band pass). */
int cel_band(float intensity)
{
  int count = clamp(cel_band_count, 1, MAX_CEL_BANDS);
  for (int i = 0; i < count - 1; i++) {
    if (intensity > cel_thresholds[i]) {
      return i;
    }
  }
  return count - 1;
}

float cel_factor(float intensity, float soft_width)
{
  int count = clamp(cel_band_count, 1, MAX_CEL_BANDS);
  if (soft_width <= 1e-6) {
    for (int i = 0; i < count - 1; i++) {
      if (intensity > cel_thresholds[i]) {
        return cel_factors[i];
      }
    }
    return cel_factors[count - 1];
  }
  /* Soft edges: climb from the lowest band, blending across each threshold over ~1 pixel. */
  float factor = cel_factors[count - 1];
  for (int i = count - 2; i >= 0; i--) {
    float t = cel_thresholds[i];
    factor = mix(factor, cel_factors[i], smoothstep(t - soft_width, t + soft_width, intensity));
  }
  return factor;
}
