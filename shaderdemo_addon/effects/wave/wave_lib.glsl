/* Sine-wave displacement along object-space Z: the wave's filler of the vertex slot. Mirrored in float64 by
 * effects/wave/__init__.py. object_data.wave = (height, k = 2 pi / wavelength, phase in [0, 2 pi), mode). */

/* (f, df/dx, df/dy) of the displacement at object-space p. */
vec3 wave_height_and_gradient(vec2 p, vec4 wave)
{
  float h = wave.x, k = wave.y, phase = wave.z;
  int mode = int(wave.w + 0.5);
  if (mode == WAVE_MODE_X) {
    float a = k * p.x + phase;
    return vec3(h * sin(a), h * k * cos(a), 0.0);
  }
  if (mode == WAVE_MODE_Y) {
    float a = k * p.y + phase;
    return vec3(h * sin(a), 0.0, h * k * cos(a));
  }
  if (mode == WAVE_MODE_CROSSED) {
    float a = k * p.x + phase, b = k * p.y + phase;
    return vec3(0.5 * h * (sin(a) + sin(b)), 0.5 * h * k * cos(a), 0.5 * h * k * cos(b));
  }
  /* WAVE_MODE_RADIAL */
  float r = length(p);
  float a = k * r + phase;
  vec2 outward = (r > 1e-12) ? p / r : vec2(0.0); /* the tip at r = 0 keeps its normal */
  return vec3(h * sin(a), h * k * cos(a) * outward);
}

/* Displace a vertex and carry its normal with the surface: the normal of p + f(x, y) z
 * is n - n.z (df/dx, df/dy, 0) (the inverse-transpose of the displacement's Jacobian). */
void wave_displace(inout vec3 position, inout vec3 normal)
{
  if (object_data.wave.x == 0.0) {
    return;
  }
  vec3 f = wave_height_and_gradient(position.xy, object_data.wave);
  position.z += f.x;
  normal -= normal.z * vec3(f.y, f.z, 0.0);
}
