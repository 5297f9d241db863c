#include "lighting_lib.glsl"

/* LIT: base colour x saturate(ambient + sum of sun Lambert). UNLIT: base colour. */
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
  vec3 light = (shading_model == 0) ? light_intensity(n) : vec3(1.0);
  out_color = vec4(light * base.rgb, 1.0);
}
