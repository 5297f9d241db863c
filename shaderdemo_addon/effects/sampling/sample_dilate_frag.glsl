/* The changing pixels grown by `reach` pixels (render/sparse_samples.py): a later sample reads the
 * first sample's image up to `reach` pixels away (the two samples' jitter apart), so every texel it
 * reads must be smooth. */
void main()
{
  ivec2 p = ivec2(gl_FragCoord.xy);
  ivec2 last = textureSize(source, 0) - 1;
  float changes = 0.0;
  for (int y = -reach; y <= reach; y++) {
    for (int x = -reach; x <= reach; x++) {
      changes = max(changes, texelFetch(source, clamp(p + ivec2(x, y), ivec2(0), last), 0).r);
    }
  }
  out_color = vec4(changes);
}
