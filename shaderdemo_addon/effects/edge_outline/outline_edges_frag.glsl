/* Screen-space outline: a pixel is on an outline when, at the object's width in pixels, a
 * neighbour belongs to another object (or the background), lies at a clearly different
 * depth, or faces a clearly different way (inner creases). Only objects that asked for it
 * (scene_normal.a = their palette slot) are outlined; everything else is discarded. */
#include "depth_lib.glsl"

float view_depth(ivec2 texel)
{
  return view_depth(texelFetch(depth_texture, texel, 0).r);
}

void main()
{
  ivec2 last = textureSize(normal_texture, 0) - 1;
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 here = texelFetch(normal_texture, p, 0);
  int id_here = int(here.a + 0.5);
  float z_here = view_depth(p);
  int id_edge = 0;
  const ivec2 directions[4] = ivec2[4](ivec2(1, 0), ivec2(-1, 0), ivec2(0, 1), ivec2(0, -1));
  for (int k = 0; k < 4; k++) {
    for (int pass_id = 0; pass_id < 2; pass_id++) {
      /* reach: the width of this pixel's object, or (second try) of the neighbour's */
      int reach_id = id_here;
      if (pass_id == 1) {
        ivec2 near = clamp(p + directions[k], ivec2(0), last);
        reach_id = int(texelFetch(normal_texture, near, 0).a + 0.5);
      }
      if (reach_id <= 0) {
        continue;
      }
      int reach = max(1, int(palette.entries[reach_id].w * 0.5 + 0.5)); /* both sides: ~width px */
      ivec2 q = clamp(p + directions[k] * reach, ivec2(0), last);
      vec4 there = texelFetch(normal_texture, q, 0);
      int id_there = int(there.a + 0.5);
      if (id_here == 0 && id_there == 0) {
        continue;
      }
      bool silhouette = id_here != id_there;
      float z_there = view_depth(q);
      bool step = abs(z_here - z_there) > depth_threshold * max(min(abs(z_here), abs(z_there)), 1e-6);
      bool crease = dot(here.xyz, there.xyz) < crease_cosine;
      if (silhouette || step || crease) {
        id_edge = max(id_edge, (id_here > 0) ? id_here : id_there);
      }
    }
  }
  if (id_edge == 0) {
    discard;
  }
  out_color = vec4(palette.entries[id_edge].rgb, 1.0);
}
