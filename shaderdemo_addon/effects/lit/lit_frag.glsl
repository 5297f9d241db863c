#include "lighting_lib.glsl"
#include "surface_lib.glsl"

/* SHADING_MODEL_LIT: the shading slot's (Principled) or lit_color, + lit terms; SHADING_MODEL_UNLIT: base + terms. */
void main()
{
  int shading_model = int(object_data.lit_shading.x + 0.5); /* effects/lit: OBJECT_DATA */
  SurfacePoint s = surface_point();
  slot_normal(s);
  vec3 terms = slot_lit_terms(s);
  vec3 light, color;
  if (!slot_shading(s, terms, light, color)) {
    vec3 specular;
    light = lit_light(s.normal, s.position, specular);
    color = (shading_model == SHADING_MODEL_LIT) ? lit_color(light, specular + terms, s.base.rgb) : s.base.rgb + terms;
  }
  slot_after_lighting(s, color);
  surface_alpha_test(s.base.a);
  out_color = surface_final_color(color, s.base.a);
  /* the light target is RGBA16F, whose largest finite value is 65504 */
  write_surface_outputs(s.normal, (shading_model == SHADING_MODEL_LIT) ? min(light, vec3(65504.0)) : vec3(1.0), color);
  write_render_passes(s.normal, s.base.rgb, color, shading_model == SHADING_MODEL_LIT, 1.0, 0.0);
}
