#include "wave_lib.glsl"
#include "common_lib.glsl"

/* Inverted hull: the object's own vertices (waved like its surface) pushed out along the
 * normal smoothed over coincident corners (`hull.xyz`) by `hull.w` widths, so hard edges leave
 * no gaps and every face there moves out by one width. The width is in world units, or in
 * pixels at any distance: converted at the vertex's depth with the projection's y scale (the
 * length of view_projection's second row, which the view's rotation leaves alone). */
void main()
{
  vec3 position = pos;
  vec3 normal = hull.xyz;
  wave_displace(position, normal);
  vec4 world = object_data.model * vec4(position, 1.0);
  vec3 n = safe_normalize(mat3(object_data.normal_matrix) * normal * outline_normal_sign, vec3(0.0));
  float width = outline_width;
  if (outline_in_pixels != 0) {
    float w = max((frame.view_projection * world).w, 1e-6);
    mat4 m = frame.view_projection;
    float y_scale = max(length(vec3(m[0][1], m[1][1], m[2][1])), 1e-20);
    width *= 2.0 * w / (viewport_size.y * y_scale);
  }
  gl_Position = frame.view_projection * vec4(world.xyz + n * (width * hull.w), 1.0);
}
