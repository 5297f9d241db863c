/* Cel bands (the object's ObjectData members cel_bands.x: the count, cel_thresholds, cel_factors: four a
 * vec4): thresholds sorted from high to low; an intensity exactly at a threshold falls in the band below
 * (`>`). Mirrored by effects/cel/__init__.py: cel_reference. */
#define CEL_THRESHOLD(i) object_data.cel_thresholds[(i) / 4][(i) % 4]
#define CEL_FACTOR(i) object_data.cel_factors[(i) / 4][(i) % 4]
#define CEL_BAND_COUNT clamp(int(object_data.cel_bands.x + 0.5), 1, MAX_CEL_BANDS)

/* The band an intensity falls in by the hard rule: 0 the brightest .. count - 1 (the Cel Band pass). */
int cel_band(float intensity)
{
  int count = CEL_BAND_COUNT;
  for (int i = 0; i < count - 1; i++) {
    if (intensity > CEL_THRESHOLD(i)) {
      return i;
    }
  }
  return count - 1;
}

float cel_factor(float intensity, float soft_width)
{
  int count = CEL_BAND_COUNT;
  if (soft_width <= 1e-6) {
    for (int i = 0; i < count - 1; i++) {
      if (intensity > CEL_THRESHOLD(i)) {
        return CEL_FACTOR(i);
      }
    }
    return CEL_FACTOR(count - 1);
  }
  /* Soft edges: climb from the lowest band, blending across each threshold over ~1 pixel. */
  float factor = CEL_FACTOR(count - 1);
  for (int i = count - 2; i >= 0; i--) {
    float t = CEL_THRESHOLD(i);
    factor = mix(factor, CEL_FACTOR(i), smoothstep(t - soft_width, t + soft_width, intensity));
  }
  return factor;
}
