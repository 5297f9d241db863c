#include "lighting_lib.glsl"
#include "surface_lib.glsl"

/* SHADING_MODEL_LIT: lit_color (suns, spots, points, ambient). SHADING_MODEL_UNLIT: base colour. Then + emission. */
void main()
{
  vec3 n = surface_normal();
  vec4 base = surface_base_color();
  vec3 specular;
  vec3 light = lit_light(n, v_world_position, specular);
  vec3 color = (shading_model == SHADING_MODEL_LIT) ? lit_color(light, specular, base.rgb) : base.rgb;
  surface_alpha_test(base.a);
  out_color = surface_final_color(color, base.a);
  /* the light target is RGBA16F, whose largest finite value is 65504 */
  write_surface_outputs(n, (shading_model == SHADING_MODEL_LIT) ? min(light, vec3(65504.0)) : vec3(1.0), color);
  write_render_passes(n, base.rgb, color, shading_model == SHADING_MODEL_LIT, 1.0, 0.0);
}
