#include "material_texture.glsl"

/* A caster's alpha, from the same source its surface's is (constant x the image's alpha): Alpha Clip
 * casts where alpha reaches the threshold; Dithered and Blended (EEVEE's transparent shadows) where it
 * beats a threshold dithered over the map's texels and turned by alpha_seed each render sample, so the
 * samples' shadows average to the alpha. */
void main()
{
  float alpha = base_color.a;
  if (((material_mode >> 5) & 1) != 0) {
    alpha *= image_color(v_uv).a;
  }
  alpha = clamp(alpha, 0.0, 1.0);
  bool clipped = ((material_mode >> 6) & 3) == MATERIAL_ALPHA_CLIP;
  if (clipped ? alpha < emission.w : alpha <= fract(pixel_hash(gl_FragCoord.xy) + alpha_seed)) {
    discard;
  }
}
