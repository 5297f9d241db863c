/* Jump flood, one pass at `flood_step` pixels: each pixel keeps the nearest of the seeds known to
 * itself and to its 8 neighbours `flood_step` away (seed_texture: x, y, slot; slot 0 = none).
 * Steps halve from the widest outline's power of two down to 1 (then 1 once more: JFA+1), so
 * every pixel within that reach ends with its nearest silhouette pixel (JFA's rare misses are
 * a fraction of a pixel off). */
void main()
{
  ivec2 last = textureSize(seed_texture, 0) - 1;
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec2 here = vec2(p);
  vec4 best = vec4(0.0);
  float best_d2 = 3.4e38;
  for (int dy = -1; dy <= 1; dy++) {
    for (int dx = -1; dx <= 1; dx++) {
      ivec2 q = p + ivec2(dx, dy) * flood_step;
      if (any(lessThan(q, ivec2(0))) || any(greaterThan(q, last))) {
        continue;
      }
      vec4 seed = texelFetch(seed_texture, q, 0);
      if (seed.z < 0.5) {
        continue;
      }
      vec2 offset = seed.xy - here;
      float d2 = dot(offset, offset);
      if (d2 < best_d2) {
        best_d2 = d2;
        best = seed;
      }
    }
  }
  out_color = best;
}
