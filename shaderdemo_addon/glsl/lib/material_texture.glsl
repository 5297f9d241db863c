/* A material's inputs as the surface shaders and the shadow casters with alpha (effects/shadows) read
 * them: the material_mode bits, its image, the dithered-alpha threshold. Needs the `material_mode`
 * push constant and the `base_texture` sampler (effects/lit/material_uniforms.py sets both). */

/* material_mode, packed by effects/lit/material_uniforms.py: bits 0-1 the colour source
 * (MATERIAL_COLOR_*), bits 2-3 the image's extension (REPEAT, EXTEND, CLIP, MIRROR), bit 4 closest
 * interpolation, bit 5 alpha from the image, bits 6-7 the alpha mode (MATERIAL_ALPHA_*), bits 8 and
 * up the material's pass index. */
#define MATERIAL_COLOR_CONSTANT 0
#define MATERIAL_COLOR_IMAGE 1
#define MATERIAL_COLOR_ATTRIBUTE 2
#define MATERIAL_ALPHA_OPAQUE 0
#define MATERIAL_ALPHA_CLIP 1
#define MATERIAL_ALPHA_HASHED 2
#define MATERIAL_ALPHA_BLEND 3

int material_alpha_mode()
{
  return (material_mode >> 6) & 3;
}

/* One texel of the image with Blender's Image Texture extension (the sampler only clamps). */
vec4 image_texel(ivec2 p, ivec2 size, int extension)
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
  return texelFetch(base_texture, p, 0);
}

/* The image at uv, bilinear (or closest) over texels wrapped by the extension. */
vec4 image_color(vec2 uv)
{
  ivec2 size = max(textureSize(base_texture, 0), ivec2(1));
  int extension = (material_mode >> 2) & 3;
  vec2 x = uv * vec2(size);
  if (((material_mode >> 4) & 1) != 0) {
    return image_texel(ivec2(floor(x)), size, extension);
  }
  x -= 0.5;
  ivec2 p = ivec2(floor(x));
  vec2 f = x - floor(x);
  vec4 bottom = mix(image_texel(p, size, extension), image_texel(p + ivec2(1, 0), size, extension), f.x);
  vec4 top = mix(image_texel(p + ivec2(0, 1), size, extension), image_texel(p + ivec2(1, 1), size, extension), f.x);
  return mix(bottom, top, f.y);
}

/* A stable per-pixel threshold in [0, 1) for dithered (hashed) alpha. */
float alpha_hash(vec2 pixel)
{
  return fract(52.9829189 * fract(dot(pixel, vec2(0.06711056, 0.00583715))));
}
