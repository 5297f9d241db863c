/* An Image Texture node's lookup as Blender's GLSL does it: its Extension (REPEAT, EXTEND, CLIP,
 * MIRROR: effects/lit/material_uniforms.py's EXTENSIONS order) and Interpolation (linear, or closest)
 * applied on texel fetches, since the samplers only clamp. The surfaces' base colour
 * (surface_lib.glsl) and a normal map's image (effects/normal_map) read their images with it. */

/* One texel of `image` with the extension. */
vec4 image_texel(sampler2D image, ivec2 p, ivec2 size, int extension)
{
  if (extension == 0) { /* REPEAT */
    p = ((p % size) + size) % size;
  }
  else if (extension == 2) { /* CLIP: transparent black outside */
    if (any(lessThan(p, ivec2(0))) || any(greaterThanEqual(p, size))) {
      return vec4(0.0);
    }
  }
  else if (extension == 3) { /* MIRROR */
    ivec2 period = 2 * size;
    p = ((p % period) + period) % period;
    p = ivec2(mix(vec2(p), vec2(period - 1 - p), greaterThanEqual(p, size)));
  }
  p = clamp(p, ivec2(0), size - 1); /* EXTEND */
  return texelFetch(image, p, 0);
}

/* `image` at uv, bilinear (or closest) over texels wrapped by the extension. */
vec4 image_lookup(sampler2D image, vec2 uv, int extension, bool closest)
{
  ivec2 size = max(textureSize(image, 0), ivec2(1));
  vec2 x = uv * vec2(size);
  if (closest) {
    return image_texel(image, ivec2(floor(x)), size, extension);
  }
  x -= 0.5;
  ivec2 p = ivec2(floor(x));
  vec2 f = x - floor(x);
  vec4 bottom = mix(image_texel(image, p, size, extension), image_texel(image, p + ivec2(1, 0), size, extension), f.x);
  vec4 top = mix(image_texel(image, p + ivec2(0, 1), size, extension), image_texel(image, p + ivec2(1, 1), size, extension), f.x);
  return mix(bottom, top, f.y);
}
