/* A Principled BSDF's Metallic, Roughness, Specular IOR Level and Alpha read from one image or colour
 * attribute (effects/principled_maps: the fillers of the normal slot, for the alpha before the alpha test,
 * and of the principled_inputs slot). The source is looked up once, in the normal slot
 * (principled_map_sample), for every input it feeds; each input is a row of the material's table
 * `principled_map_table` (scene/principled_maps.py): texel 0 the channel weights dotted with the source's
 * value, then the node chain's value at PRINCIPLED_MAP_SIZE channel values over [0, 1], interpolated
 * linearly (every chain costs the same).
 * principled_map_mode: bits 0-3 the rows read (metallic, roughness, dielectric F0, alpha), bits 4-5 the
 * image's extension, bit 6 closest, bit 7 no image (EEVEE's magenta texel), bit 8 the colour attribute
 * (v_color) in place of the image. */

#include "image_lib.glsl"
#include "surface_point.glsl"

#define PRINCIPLED_MAP_SIZE 256

vec4 principled_map_texel = vec4(0.0); /* the source's value at the point: principled_map_sample */

/* Row `row`'s value for the source's value: finite and within the socket's range (the table is). */
float principled_map_value(int row)
{
  float x = dot(principled_map_texel, texelFetch(principled_map_table, ivec2(0, row), 0));
  x = (isnan(x) ? 0.0 : clamp(x, 0.0, 1.0)) * float(PRINCIPLED_MAP_SIZE - 1);
  float i = min(floor(x), float(PRINCIPLED_MAP_SIZE - 2));
  float a = texelFetch(principled_map_table, ivec2(1 + int(i), row), 0).x;
  float b = texelFetch(principled_map_table, ivec2(2 + int(i), row), 0).x;
  return mix(a, b, x - i);
}

/* The normal slot's filler: the source looked up once, and the alpha from it (the family's alpha test
 * and blending read s.base.a after the slots). */
void principled_map_sample(inout SurfacePoint s)
{
  int mode = principled_map_mode;
  principled_map_texel = vec4(1.0, 0.0, 1.0, 1.0);
  if (((mode >> 8) & 1) != 0) {
    principled_map_texel = v_color;
  }
  else if (((mode >> 7) & 1) == 0) {
    principled_map_texel = image_lookup(principled_map_texture, v_uv, (mode >> 4) & 3, ((mode >> 6) & 1) != 0);
  }
  if ((mode & 8) != 0) {
    s.base.a = principled_map_value(3);
  }
}

/* The principled_inputs slot's filler: the BSDF's inputs from the source. */
void principled_map_inputs(SurfacePoint s, inout vec4 params, inout vec4 tint)
{
  int mode = principled_map_mode;
  if ((mode & 1) != 0) {
    params.x = principled_map_value(0);
  }
  if ((mode & 2) != 0) {
    params.y = principled_map_value(1);
  }
  if ((mode & 4) != 0) {
    params.z = principled_map_value(2);
  }
}
