/* Jump flood, one pass at `flood_step` pixels: each pixel keeps the nearest of the seeds known to
 * itself and to its 8 neighbours `flood_step` away (seed_texture: x, y, slot; slot 0 = none).
 * Steps halve from the widest outline's power of two down to 1 (then 1 once more: JFA+1), so
 * every pixel within that reach ends with its nearest silhouette pixel (JFA's rare misses are
 * a fraction of a pixel off). Neighbours past the edge read the edge texel (clamped): a seed
 * there is a real seed, so the result is the same; no branch per neighbour (llvmpipe runs this
 * much faster as straight-line code). */
float seed_distance2(vec4 seed, vec2 here)
{
  vec2 offset = seed.xy - here;
  return seed.z > 0.5 ? dot(offset, offset) : 3.4e38;
}

void main()
{
  ivec2 last = textureSize(seed_texture, 0) - 1;
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec2 here = vec2(p);
  vec4 best = texelFetch(seed_texture, p, 0);
  float best_d2 = seed_distance2(best, here);
  const ivec2 around[8] = ivec2[8](ivec2(-1, -1), ivec2(0, -1), ivec2(1, -1), ivec2(-1, 0), ivec2(1, 0),
                                   ivec2(-1, 1), ivec2(0, 1), ivec2(1, 1));
  for (int k = 0; k < 8; k++) {
    vec4 seed = texelFetch(seed_texture, clamp(p + around[k] * flood_step, ivec2(0), last), 0);
    float d2 = seed_distance2(seed, here);
    bool nearer = d2 < best_d2;
    best = nearer ? seed : best;
    best_d2 = nearer ? d2 : best_d2;
  }
  out_color = best_d2 < 3.0e38 ? best : vec4(0.0);
}
