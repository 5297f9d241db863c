/* A later sample where nothing changes (render/sparse_samples.py): the first sample's colour read
 * `shift` pixels away (first sample's jitter minus this one's: where this sample's surface point lies
 * in the first image), drawn at the near plane so that no depth-tested surface shades the pixel
 * again; the changing pixels are left to the surface passes. */
void main()
{
  ivec2 p = ivec2(gl_FragCoord.xy);
  if (texelFetch(changes, p, 0).r > 0.5) {
    discard;
  }
  out_color = shift == vec2(0.0) ? texelFetch(first, p, 0)
                                 : texture(first, (gl_FragCoord.xy + shift) / vec2(textureSize(first, 0)));
}
