/* Screen-space outline, composited premultiplied over the frame.
 *
 * Outside every outlined silhouette (scene_normal.a = 0): the distance to the nearest outlined
 * pixel from the jump flood (seed_texture: its x, y and palette slot); the outline covers
 * distance <= that object's width, with one pixel of anti-aliased coverage from the fractional
 * distance (coverage 0.5 exactly at the width).
 *
 * Inside an outlined object: inner lines as before, where a neighbour at the object's reach (half
 * its width, at most MAX_INNER_REACH pixels) belongs to another outlined object, lies at a clearly
 * different depth, or faces a clearly different way (creases). */
#include "depth_lib.glsl"

#define MAX_INNER_REACH 4

/* The line's premultiplied colour over the frame, and over the Outline render pass when it is made. */
void write_outline(vec4 color)
{
  out_color = color;
#ifdef WRITE_PASS_OUTLINE
  out_outline = color;
#endif
}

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
  if (id_here == 0) {
    vec4 seed = texelFetch(seed_texture, p, 0);
    int slot = int(seed.z + 0.5);
    if (slot <= 0) {
      discard;
    }
    float coverage = clamp(palette.entries[slot].w + 0.5 - distance(seed.xy, vec2(p)), 0.0, 1.0);
    if (coverage <= 0.0) {
      discard;
    }
    write_outline(vec4(palette.entries[slot].rgb * coverage, coverage));
    return;
  }
  float z_here = view_depth(p);
  int reach = clamp(int(palette.entries[id_here].w * 0.5 + 0.5), 1, MAX_INNER_REACH);
  const ivec2 directions[4] = ivec2[4](ivec2(1, 0), ivec2(-1, 0), ivec2(0, 1), ivec2(0, -1));
  bool edge = false;
  for (int k = 0; k < 4; k++) {
    ivec2 q = clamp(p + directions[k] * reach, ivec2(0), last);
    vec4 there = texelFetch(normal_texture, q, 0);
    int id_there = int(there.a + 0.5);
    if (id_there == 0) {
      continue; /* the silhouette: drawn outside by the distance field */
    }
    float z_there = view_depth(q);
    bool step = abs(z_here - z_there) > depth_threshold * max(min(abs(z_here), abs(z_there)), 1e-6);
    bool crease = dot(here.xyz, there.xyz) < crease_cosine;
    edge = edge || id_here != id_there || step || crease;
  }
  if (!edge) {
    discard;
  }
  write_outline(vec4(palette.entries[id_here].rgb, 1.0));
}
