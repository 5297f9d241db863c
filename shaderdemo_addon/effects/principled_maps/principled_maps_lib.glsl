/* A Principled BSDF's Metallic, Roughness and Specular IOR Level read from one image (effects/principled_maps:
 * the principled_inputs slot's filler). The image is looked up once (image_lib.glsl, with its extension and
 * interpolation); each input is a row of the material's table `principled_map_table` (scene/principled_maps.py):
 * texel 0 the channel weights dotted with the image's texel, then the node chain's value at
 * PRINCIPLED_MAP_SIZE channel values over [0, 1], interpolated linearly (every chain costs the same).
 * principled_map_mode: bits 0-2 the rows read (metallic, roughness, dielectric F0), bits 3-4 the image's
 * extension, bit 5 closest, bit 6 no image (EEVEE's magenta texel), bit 7 the colour attribute (v_color) in
 * place of the image. */

#include "image_lib.glsl"
#include "surface_point.glsl"

#define PRINCIPLED_MAP_SIZE 256

/* Row `row`'s value for the image's texel: finite and within the socket's range (the table is). */
float principled_map_value(vec4 texel, int row)
{
  float x = dot(texel, texelFetch(principled_map_table, ivec2(0, row), 0));
  x = (isnan(x) ? 0.0 : clamp(x, 0.0, 1.0)) * float(PRINCIPLED_MAP_SIZE - 1);
  float i = min(floor(x), float(PRINCIPLED_MAP_SIZE - 2));
  float a = texelFetch(principled_map_table, ivec2(1 + int(i), row), 0).x;
  float b = texelFetch(principled_map_table, ivec2(2 + int(i), row), 0).x;
  return mix(a, b, x - i);
}

void principled_map_inputs(SurfacePoint s, inout vec4 params, inout vec4 tint)
{
  int mode = principled_map_mode;
  vec4 texel = vec4(1.0, 0.0, 1.0, 1.0);
  if (((mode >> 7) & 1) != 0) {
    texel = v_color;
  }
  else if (((mode >> 6) & 1) == 0) {
    texel = image_lookup(principled_map_texture, v_uv, (mode >> 3) & 3, ((mode >> 5) & 1) != 0);
  }
  if ((mode & 1) != 0) {
    params.x = principled_map_value(texel, 0);
  }
  if ((mode & 2) != 0) {
    params.y = principled_map_value(texel, 1);
  }
  if ((mode & 4) != 0) {
    params.z = principled_map_value(texel, 2);
  }
}
