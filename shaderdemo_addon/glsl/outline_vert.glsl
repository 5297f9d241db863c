#include "wave_lib.glsl"
#include "common_lib.glsl"

/* Inverted hull: the object's own vertices (waved like its surface) pushed out along the
 * normal smoothed over coincident corners (`hull`), so hard edges leave no gaps. Width in
 * world units, or in pixels at any distance (the push is done in clip space). */
void main()
{
  vec3 position = pos;
  vec3 normal = hull;
  wave_displace(position, normal);
  vec4 world = object_data.model * vec4(position, 1.0);
  vec3 n = safe_normalize(mat3(object_data.normal_matrix) * normal * outline_normal_sign, vec3(0.0));
  if (outline_in_pixels == 0) {
    gl_Position = frame.view_projection * vec4(world.xyz + n * outline_width, 1.0);
    return;
  }
  vec4 clip = frame.view_projection * world;
  vec2 screen_direction = (frame.view_projection * vec4(n, 0.0)).xy * viewport_size;
  float length2 = dot(screen_direction, screen_direction);
  vec2 direction = (length2 > 1e-20) ? screen_direction * inversesqrt(length2) : vec2(0.0);
  clip.xy += direction * (2.0 * outline_width / viewport_size) * clip.w;
  gl_Position = clip;
}
