/* A material's inputs as the surface shaders and the shadow casters with alpha (effects/shadows) read
 * them: the material_mode bits, its image, the dithered-alpha threshold. Needs the `material_mode`
 * push constant and the `base_texture` sampler (effects/lit/material_uniforms.py sets both). */

#include "common_lib.glsl"
#include "image_lib.glsl"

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

/* The material's image at uv (image_lib.glsl), with its extension and interpolation. */
vec4 image_color(vec2 uv)
{
  return image_lookup(base_texture, uv, (material_mode >> 2) & 3, ((material_mode >> 4) & 1) != 0);
}

