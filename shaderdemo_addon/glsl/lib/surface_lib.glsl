/* What the surface families' fragment stages (lit_frag.glsl, cel_frag.glsl) share around their own
 * shading: the two-sided normal, the base colour, and the extra outputs other passes ask for. */

vec3 surface_normal()
{
  vec3 n = safe_normalize(v_normal, vec3(0.0, 0.0, 1.0));
  return gl_FrontFacing ? n : -n; /* meshes are two-sided, as in Blender's viewport */
}

vec4 surface_base_color()
{
  vec4 base = base_color;
  if (use_texture != 0) {
    base *= texture(base_texture, v_uv);
  }
  return base;
}

/* `shown_light`: what the inspector's Light Intensity stage shows; `color`: the shaded colour. */
void write_surface_outputs(vec3 n, vec3 shown_light, vec3 color)
{
#ifdef WRITE_NORMALS
  out_normal = vec4(n, outline_id); /* for the screen-space outline pass */
#endif
#ifdef WRITE_LIGHT
  out_light = vec4(shown_light, 1.0); /* for the pass inspector */
#endif
#ifdef WRITE_CASCADE
  out_cascade = vec4(shadow_cascade_tint(v_world_position, color), 1.0); /* for the pass inspector */
#endif
}
