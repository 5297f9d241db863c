/* Jump flood, first pass: every pixel of an outlined object (scene_normal.a = its palette slot)
 * is its own seed: (x, y) of its centre in pixels, z = the slot; z = 0 elsewhere (no seed). */
void main()
{
  ivec2 p = ivec2(gl_FragCoord.xy);
  int slot = int(texelFetch(normal_texture, p, 0).a + 0.5);
  out_color = slot > 0 ? vec4(vec2(p), float(slot), 1.0) : vec4(0.0);
}
