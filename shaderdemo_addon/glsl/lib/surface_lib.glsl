/* What the surface families' fragment stages (lit_frag.glsl, cel_frag.glsl) share around their own
 * shading: the point they shade (its two-sided normal, view and base colour), the slots effects fill,
 * and the extra outputs other passes ask for. */

#include "image_lib.glsl"
#include "surface_slots.glsl"
#include "material_texture.glsl"

#ifdef RENDER_PASSES
vec4 out_color; /* a render-pass draw writes the passes alone (write_render_passes) */
#endif

vec3 surface_normal()
{
  vec3 n = safe_normalize(v_normal, vec3(0.0, 0.0, 1.0));
  return gl_FrontFacing ? n : -n; /* meshes are two-sided, as in Blender's viewport */
}

/* The material's colour and alpha: base_color, times the image or the colour attribute when it
 * has one (they are the base colour: base_color is 1 unless a node scales it). */
vec4 surface_base_color()
{
  vec4 base = base_color;
#ifndef SURFACE_NO_IMAGE /* compiled out where no material of the object has an image (surface_variants.py) */
  if ((material_mode & 3) == MATERIAL_COLOR_IMAGE || ((material_mode >> 5) & 1) != 0) {
    vec4 image = image_color(v_uv);
    if ((material_mode & 3) == MATERIAL_COLOR_IMAGE) {
      base.rgb *= image.rgb;
    }
    if (((material_mode >> 5) & 1) != 0) {
      base.a *= image.a;
    }
  }
  else
#endif
  if ((material_mode & 3) == MATERIAL_COLOR_ATTRIBUTE) {
    base.rgb *= v_color.rgb;
  }
  base.a = clamp(base.a, 0.0, 1.0);
  return base;
}

/* The point this fragment shades, before the slots change it (surface_slots.glsl). */
SurfacePoint surface_point()
{
  SurfacePoint s;
  s.position = v_world_position;
  s.normal = surface_normal();
  s.view = view_vector(v_world_position);
  s.base = surface_base_color();
  return s;
}

/* Alpha Clip and Dithered drop the fragment where it is not covered; Blended keeps it. */
void surface_alpha_test(float alpha)
{
#ifndef SURFACE_NO_ALPHA_TEST /* compiled out where no material of the object may discard (surface_variants.py) */
  int mode = material_alpha_mode();
  if ((mode == MATERIAL_ALPHA_CLIP && alpha < emission.w) ||
      (mode == MATERIAL_ALPHA_HASHED && alpha <= pixel_hash(gl_FragCoord.xy)))
  {
    discard;
  }
#endif
}

/* The shaded colour plus emission, premultiplied by alpha when the material is blended (drawn
 * with premultiplied blending over what is behind it), else opaque. */
vec4 surface_final_color(vec3 shaded, float alpha)
{
  vec3 color = shaded + emission.rgb;
  if (material_alpha_mode() == MATERIAL_ALPHA_BLEND) {
    return vec4(color * alpha, alpha);
  }
  return vec4(color, 1.0);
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

#ifdef LIGHT_GROUP_COUNT
/* Light group k's part of the shaded colour: the colour times the group's share of the light
 * (base x diffuse + specular, every light and the ambient counted: the groups add up to the colour
 * when every light is in one; where no light arrives, what is shaded anyway, as the cel bands' floor,
 * is the World's), plus the emission (and an unlit colour) of an object in the group. */
vec3 light_group_color(int k, vec3 base, vec3 shaded, bool lit, float specular_weight)
{
  vec3 own = vec3(0.0);
  float group = object_data.pass_data.y;
  bool object_group = int(floor(group + 0.5)) == LIGHT_GROUP_FIRST + k && group > -0.5;
  if (lit) {
    vec3 total = base * pass_diffuse + specular_weight * pass_specular;
    vec3 part = base * group_diffuse[k] + specular_weight * group_specular[k];
    vec3 unlit = vec3((frame.counts.w == LIGHT_GROUP_FIRST + k) ? 1.0 : 0.0);
    own = shaded * mix(unlit, part / max(total, vec3(1e-30)), greaterThan(total, vec3(1e-20)));
  }
  else if (object_group) {
    own = shaded;
  }
  return own + (object_group ? emission.rgb : vec3(0.0));
}
#endif

/* The render passes of a render-pass draw (effects/render_passes): `base` the base colour,
 * `shaded` the colour before emission, `lit` whether light shades it (the shading model), of whose
 * specular `specular_weight` is in it, `band` the cel band (1 the brightest; 0 not cel). */
void write_render_passes(vec3 n, vec3 base, vec3 shaded, bool lit, float specular_weight, float band)
{
#ifdef WRITE_PASS_NORMAL
  out_pass_normal = vec4(n, 1.0);
#endif
#ifdef WRITE_PASS_IDS
  out_pass_ids = vec4(object_data.pass_data.x, float(material_mode >> 8), band, 1.0);
#endif
#ifdef WRITE_PASS_EMISSION
  out_pass_emission = vec4(emission.rgb, 1.0);
#endif
#ifdef WRITE_PASS_SHADOW
  /* the lights' diffuse with their shadows over without (1: unshadowed, or no light) */
  out_pass_shadow = vec4(mix(vec3(1.0), pass_shadowed / max(pass_unshadowed, vec3(1e-30)),
                             greaterThan(pass_unshadowed, vec3(1e-20))), 1.0);
#endif
#ifdef WRITE_PASS_SHADOW_MAPS
  out_pass_shadow_maps = vec4(shadow_visibility(0), shadow_visibility(1), shadow_visibility(2), shadow_visibility(3));
#endif
#ifdef LIGHT_GROUP_COUNT /* at most 6 a draw (effects/render_passes: MAX_OUTPUTS) */
  out_group_0 = vec4(light_group_color(0, base, shaded, lit, specular_weight), 1.0);
#  if LIGHT_GROUP_COUNT > 1
  out_group_1 = vec4(light_group_color(1, base, shaded, lit, specular_weight), 1.0);
#  endif
#  if LIGHT_GROUP_COUNT > 2
  out_group_2 = vec4(light_group_color(2, base, shaded, lit, specular_weight), 1.0);
#  endif
#  if LIGHT_GROUP_COUNT > 3
  out_group_3 = vec4(light_group_color(3, base, shaded, lit, specular_weight), 1.0);
#  endif
#  if LIGHT_GROUP_COUNT > 4
  out_group_4 = vec4(light_group_color(4, base, shaded, lit, specular_weight), 1.0);
#  endif
#  if LIGHT_GROUP_COUNT > 5
  out_group_5 = vec4(light_group_color(5, base, shaded, lit, specular_weight), 1.0);
#  endif
#endif
}
