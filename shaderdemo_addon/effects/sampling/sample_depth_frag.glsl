/* After a later sample's surfaces, where they were not drawn (render/sparse_samples.py): the first
 * sample's depth read `shift` pixels away, as sample_reuse_frag.glsl reads its colour, for the passes
 * after the samples' surfaces that test against the depth (the light widgets). */
void main()
{
  ivec2 p = ivec2(gl_FragCoord.xy);
  if (texelFetch(changes, p, 0).r > 0.5) {
    discard;
  }
  gl_FragDepth = shift == vec2(0.0) ? texelFetch(first_depth, p, 0).r
                                    : texture(first_depth, (gl_FragCoord.xy + shift) / vec2(textureSize(first_depth, 0))).r;
  out_color = vec4(0.0);
}
