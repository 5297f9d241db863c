/* The surface families' named slots (draw/composition.py; docs/architecture.md, "Surface slots").
 * Each SLOT_<NAME> holds the calls of the fillers the variant was built with, in registry order;
 * their functions are in the fillers' own files, which the variant puts before the family's text.
 * lit_frag.glsl and cel_frag.glsl call the slots and know no filler. */

#include "surface_point.glsl"

/* The shading normal (normal maps, bump). */
void slot_normal(inout SurfacePoint s)
{
#ifdef SLOT_NORMAL
  SLOT_NORMAL
#endif
}

/* A shading model of the material's own in place of the family's Lambert (the Principled BSDF): true
 * when a filler shaded `color` (the lit `terms` in it) and `light` (the diffuse light it shows). */
bool slot_shading(SurfacePoint s, vec3 terms, out vec3 light, out vec3 color)
{
  light = vec3(0.0);
  color = vec3(0.0);
#ifdef SLOT_SHADING
  SLOT_SHADING
#endif
  return false;
}

/* A Principled BSDF's inputs at the point (bsdf_params, bsdf_tint's layout), changed where the material
 * reads them from an image (effects/principled_maps); principled_lib.glsl calls it. */
void slot_principled_inputs(SurfacePoint s, inout vec4 params, inout vec4 tint)
{
#ifdef SLOT_PRINCIPLED_INPUTS
  SLOT_PRINCIPLED_INPUTS
#endif
}

/* Terms added to the lit colour, as the specular is (a rim light): inside the family's clamp. */
vec3 slot_lit_terms(SurfacePoint s)
{
  vec3 terms = vec3(0.0);
#ifdef SLOT_LIT_TERMS
  SLOT_LIT_TERMS
#endif
  return terms;
}

/* What changes the colour after lighting, before the material's emission is added. */
void slot_after_lighting(SurfacePoint s, inout vec3 color)
{
#ifdef SLOT_AFTER_LIGHTING
  SLOT_AFTER_LIGHTING
#endif
}
