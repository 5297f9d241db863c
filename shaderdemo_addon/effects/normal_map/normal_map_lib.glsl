/* Normal maps and bump (effects/normal_map), the filler of the normal slot: the shading normal of a
 * material whose Normal input is a Normal Map or a Bump node of an Image Texture (scene/normal_inputs.py),
 * as Blender's GLSL nodes give it (node_normal_map, node_bump). Mirrored in float64 by effects/normal_map
 * (tangent_normal_reference, bump_normal_reference).
 *
 * normal_input: x strength, y the bump's distance (negative: inverted), z its filter width, w the code
 * packed by effects/normal_map: bits 0-2 NORMAL_KIND_*, bit 3 DirectX convention, bit 4 the height is
 * the image's alpha, bits 5-6 the image's extension, bit 7 closest; -1 for a material without one.
 * normal_map_object.x: -1 for a mirrored object (a negative scale), else 1. */

#include "common_lib.glsl"
#include "surface_point.glsl"
#include "image_lib.glsl"

#define NORMAL_KIND_TANGENT 0
#define NORMAL_KIND_OBJECT 1
#define NORMAL_KIND_WORLD 2
#define NORMAL_KIND_BLENDER_OBJECT 3
#define NORMAL_KIND_BLENDER_WORLD 4
#define NORMAL_KIND_BUMP 5

const vec3 LUMINANCE = vec3(0.2126, 0.7152, 0.0722); /* Blender's colour-to-float (Rec.709 scene linear) */

vec4 normal_image(vec2 uv, int code)
{
  return image_lookup(normal_map_texture, uv, (code >> 5) & 3, ((code >> 7) & 1) != 0);
}

/* Whether the fragment is on the side the mesh's normals point to (EEVEE's FrontFacing: a mirrored
 * object's winding is reversed on screen, and Blender's draw code reverses the test with it). */
bool mesh_front_facing()
{
  return gl_FrontFacing == (object_data.normal_map_object.x > 0.0);
}

/* The image's height at uv: its colour's luminance, or its alpha. */
float bump_height(vec2 uv, int code)
{
  vec4 texel = normal_image(uv, code);
  return (((code >> 4) & 1) != 0) ? texel.a : dot(texel.rgb, LUMINANCE);
}

/* node_bump: the height's screen-space slope (the height at the pixel and `filter_width` of a pixel
 * away in x and y, divided by it) tilts the normal by the surface gradient. */
vec3 bump_normal(SurfacePoint s, int code)
{
  vec3 n = s.normal;
  float filter_width = max(normal_input.z, 1e-3);
  float distance = normal_input.y * (mesh_front_facing() ? 1.0 : -1.0);
  vec3 dpdx = dFdx(s.position);
  vec3 dpdy = dFdy(s.position);
  vec3 rx = cross(dpdy, n);
  vec3 ry = cross(n, dpdx);
  float det = dot(dpdx, rx);
  float height = bump_height(v_uv, code);
  vec2 slope = (vec2(bump_height(v_uv + dFdx(v_uv) * filter_width, code),
                     bump_height(v_uv + dFdy(v_uv) * filter_width, code)) - height) / filter_width;
  vec3 gradient = slope.x * rx + slope.y * ry;
  vec3 bumped = safe_normalize(abs(det) * n - distance * sign(det) * gradient, n);
  return safe_normalize(mix(n, bumped, clamp(normal_input.x, 0.0, 1.0)), n);
}

/* node_normal_map: the image's colour as a normal in tangent, object or world space, mixed with the
 * mesh normal by the strength. */
vec3 mapped_normal(SurfacePoint s, int code)
{
  vec3 n = s.normal;
  int kind = code & 7;
  vec3 c = normal_image(v_uv, code).rgb;
  bool blender_axes = kind == NORMAL_KIND_BLENDER_OBJECT || kind == NORMAL_KIND_BLENDER_WORLD;
  vec3 t = blender_axes ? vec3(2.0, -2.0, -2.0) * c - 1.0 : 2.0 * c - 1.0;
  if (((code >> 3) & 1) != 0) {
    t.y = -t.y;
  }
  vec3 mapped;
  if (kind == NORMAL_KIND_TANGENT) {
    vec4 tangent = v_tangent;
    if (all(equal(tangent, vec4(0.0, 0.0, 0.0, 1.0)))) {
      return n; /* no tangents: the mesh normal, as EEVEE */
    }
    tangent *= mesh_front_facing() ? 1.0 : -1.0;
    vec3 bitangent = tangent.w * cross(n, tangent.xyz) * object_data.normal_map_object.x;
    mapped = t.x * tangent.xyz + t.y * bitangent + t.z * n;
  }
  else if (kind == NORMAL_KIND_OBJECT || kind == NORMAL_KIND_BLENDER_OBJECT) {
    mapped = mat3(object_data.normal_matrix) * t;
  }
  else {
    mapped = t;
  }
  mapped = safe_normalize(mapped, n);
  return safe_normalize(mix(n, mapped, max(normal_input.x, 0.0)), n);
}

void normal_map_normal(inout SurfacePoint s)
{
  int code = int(floor(normal_input.w + 0.5));
  if (code < 0 || !(normal_input.x > 0.0)) {
    return;
  }
  s.normal = ((code & 7) == NORMAL_KIND_BUMP) ? bump_normal(s, code) : mapped_normal(s, code);
}
