/* An Image Texture node's lookup as Blender's GLSL does it: its Extension (REPEAT, EXTEND, CLIP,
 * MIRROR: effects/lit/material_uniforms.py's EXTENSIONS order) and Interpolation (linear, or closest)
 * applied on texel fetches, since the samplers only clamp. The surfaces' base colour
 * (surface_lib.glsl) and a normal map's image (effects/normal_map) read their images with it.
 *
 * The four texels' columns and rows are wrapped together, in float (integers below 2^24 are exact):
 * llvmpipe runs every side of a branch: wrapping each texel by each extension made a normal-mapped
 * sphere's 8-sample F12 3.9x its plain one's, wrapped together 2.0x (benchmarks/eevee_normal_maps.py). */

/* Texel columns and rows `p` wrapped into [0, size) by the extension (CLIP: clamped, the caller masks). */
vec4 image_wrap(vec4 p, vec4 size, int extension)
{
  if (extension == 0) { /* REPEAT */
    return p - size * floor(p / size);
  }
  if (extension == 3) { /* MIRROR */
    vec4 q = p - 2.0 * size * floor(p / (2.0 * size));
    return mix(q, 2.0 * size - 1.0 - q, greaterThanEqual(q, size));
  }
  return clamp(p, vec4(0.0), size - 1.0); /* EXTEND, CLIP */
}

/* `image` at uv, bilinear (or closest) over texels wrapped by the extension; CLIP is transparent black
 * outside the image. */
vec4 image_lookup(sampler2D image, vec2 uv, int extension, bool closest)
{
  vec2 size = vec2(max(textureSize(image, 0), ivec2(1)));
  vec2 x = uv * size - (closest ? 0.0 : 0.5);
  vec2 first = floor(x);
  vec2 f = closest ? vec2(0.0) : x - first;
  vec4 p = vec4(first, first + 1.0); /* columns x0, rows y0, columns x1, rows y1 */
  ivec4 t = ivec4(image_wrap(p, size.xyxy, extension));
  vec4 c00 = texelFetch(image, t.xy, 0);
  vec4 c10 = texelFetch(image, t.zy, 0);
  vec4 c01 = texelFetch(image, t.xw, 0);
  vec4 c11 = texelFetch(image, t.zw, 0);
  if (extension == 2) { /* CLIP */
    vec4 inside = vec4(greaterThanEqual(p, vec4(0.0))) * vec4(lessThan(p, size.xyxy));
    c00 *= inside.x * inside.y;
    c10 *= inside.z * inside.y;
    c01 *= inside.x * inside.w;
    c11 *= inside.z * inside.w;
  }
  return mix(mix(c00, c10, f.x), mix(c01, c11, f.x), f.y);
}
