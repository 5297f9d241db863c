#include "lighting_lib.glsl"

/* SHADING_MODEL_LIT: lit_color (suns, spots, points, ambient). SHADING_MODEL_UNLIT: base colour. */
void main()
{
  vec3 n = safe_normalize(v_normal, vec3(0.0, 0.0, 1.0));
  if (!gl_FrontFacing) {
    n = -n; /* meshes are two-sided, as in Blender's viewport */
  }
  vec4 base = base_color;
  if (use_texture != 0) {
    base *= texture(base_texture, v_uv);
  }
  vec3 specular;
  vec3 light = lit_light(n, v_world_position, specular);
  vec3 color = (shading_model == SHADING_MODEL_LIT) ? lit_color(light, specular, base.rgb) : base.rgb;
  out_color = vec4(color, 1.0);
#ifdef WRITE_NORMALS
  out_normal = vec4(n, outline_id); /* for the screen-space outline pass */
#endif
#ifdef WRITE_LIGHT
  /* for the pass inspector; its target is RGBA16F, whose largest finite value is 65504 */
  out_light = vec4((shading_model == SHADING_MODEL_LIT) ? min(light, vec3(65504.0)) : vec3(1.0), 1.0);
#endif
#ifdef WRITE_CASCADE
  out_cascade = vec4(shadow_cascade_tint(v_world_position, color), 1.0); /* for the pass inspector */
#endif
}
