#include "vertex_slot.glsl"
#include "common_lib.glsl"

/* The hull's inputs are snorm int16 (hull.py: compact_hull): hull.w is the push over HULL_PUSH_CAP,
 * hull_a.w the count of distinct normals over HULL_FACE_SLOTS + 1.
 *
 * Inverted hull: the object's own vertices (moved like its surface) pushed out so that the
 * outline is `outline_width` wide (world units, or pixels at any distance) on every silhouette
 * edge, with no gaps: every corner at one position moves to the same place.
 *
 * On a silhouette corner (a front and a back face among the distinct normals `hull_a/b/c`
 * meet there: their edge runs along the cross product of their normals), the push is the
 * screen-space mitre of those edges' outward normals, so each edge moves out by the width in
 * pixels. Elsewhere (smooth surfaces, corners off the silhouette, over three distinct normals)
 * it is `hull.w` widths along `hull.xyz`, which offsets every face there by one width. */

/* outline_mitre_limit: most widths a corner moves on screen (an SVG stroke's miterlimit): a
 * longer push, at a sharp corner or along a steep smoothed normal, is cut to it (a bevel at the
 * limit: the corner's tip is cut off at that distance). outline_depth_offset: widths the hull is
 * moved away from the viewer along the view ray (no change on screen), so hull faces that an
 * outward push brought in front of the surface nearby (concave regions: the eye sockets of a
 * flat-shaded Suzanne) fall behind it again. outline_smoothed: push every corner one width along
 * its smoothed normal (the bakers' outline normals), without the silhouette mitre. */

vec3 world_normal(vec3 n)
{
  return safe_normalize(mat3(object_data.normal_matrix) * n * outline_normal_sign, vec3(0.0));
}

vec2 screen_of(vec3 world_point)
{
  vec4 clip = frame.view_projection * vec4(world_point, 1.0);
  return clip.xy / max(abs(clip.w), 1e-20) * 0.5 * viewport_size;
}

/* Outward screen normal of the silhouette edge between faces n_front and n_back through `world`
 * (zero when the edge is seen end on). `away`: a screen direction pointing out of the object. */
vec2 edge_outward(vec3 world, vec3 n_front, vec3 n_back, float pixel, vec2 away)
{
  vec3 edge = cross(n_front, n_back);
  if (dot(edge, edge) < 1e-12) {
    return vec2(0.0);
  }
  vec2 along = screen_of(world + normalize(edge) * pixel) - screen_of(world);
  float length2 = dot(along, along);
  if (length2 < 1e-8) {
    return vec2(0.0);
  }
  vec2 normal = vec2(-along.y, along.x) * inversesqrt(length2);
  return dot(normal, away) < 0.0 ? -normal : normal;
}

/* The screen-space mitre (pixels) of the silhouette edges through this corner; false when the
 * corner is on none. */
bool silhouette_push(vec3 world, vec3 towards_viewer, float width_px, float pixel, vec2 away, out vec2 push)
{
  int count = (outline_smoothed != 0) ? 0 : int(hull_a.w * float(HULL_FACE_SLOTS + 1) + 0.5);
  push = vec2(0.0);
  if (count < 2) {
    return false;
  }
  vec3 normals[3] = vec3[3](world_normal(hull_a.xyz), world_normal(hull_b.xyz), world_normal(hull_c.xyz));
  vec2 outward[2] = vec2[2](vec2(0.0), vec2(0.0));
  int found = 0;
  for (int i = 0; i < 3; i++) {
    for (int j = i + 1; j < 3; j++) {
      if (j >= count || found == 2) {
        continue;
      }
      bool front_i = dot(normals[i], towards_viewer) > 0.0;
      bool front_j = dot(normals[j], towards_viewer) > 0.0;
      if (front_i == front_j) {
        continue;
      }
      vec2 u = edge_outward(world, front_i ? normals[i] : normals[j], front_i ? normals[j] : normals[i], pixel, away);
      if (dot(u, u) > 0.0) {
        outward[found] = u;
        found += 1;
      }
    }
  }
  if (found == 0) {
    return false;
  }
  if (found == 1) {
    push = outward[0] * width_px;
    return true;
  }
  vec2 mitre = (outward[0] + outward[1]) / max(1.0 + dot(outward[0], outward[1]), 1e-6);
  push = mitre * width_px;
  return true;
}

void main()
{
  vec3 position = pos;
  vec3 normal = hull.xyz;
  slot_vertex(position, normal);
  vec4 world = object_data.model * vec4(position, 1.0);
  vec3 n = world_normal(normal);
  vec4 clip = frame.view_projection * world;
  mat4 m = frame.view_projection;
  float y_scale = max(length(vec3(m[0][1], m[1][1], m[2][1])), 1e-20);
  float pixel = 2.0 * max(clip.w, 1e-6) / (viewport_size.y * y_scale); /* world size of a pixel here */
  float width_px = (outline_in_pixels != 0) ? outline_width : outline_width / pixel;
  vec3 towards_viewer = (frame.camera_position.w > 0.5) ? safe_normalize(frame.camera_position.xyz - world.xyz, n) :
                                                          frame.camera_position.xyz;
  vec2 away = screen_of(world.xyz + n * pixel) - screen_of(world.xyz);
  vec3 back = world.xyz - towards_viewer * (outline_depth_offset * width_px * pixel);
  vec2 push;
  if (!silhouette_push(world.xyz, towards_viewer, width_px, pixel, away, push)) {
    float reach = (outline_smoothed != 0) ? 1.0 : abs(hull.w) * HULL_PUSH_CAP;
    push = screen_of(world.xyz + n * (width_px * pixel * reach)) - screen_of(world.xyz);
  }
  float limit = outline_mitre_limit * width_px;
  float length_px = length(push);
  push *= (length_px > limit) ? limit / length_px : 1.0;
  clip = frame.view_projection * vec4(back, 1.0);
  clip.xy += push * (2.0 / viewport_size) * clip.w;
  gl_Position = clip;
}
