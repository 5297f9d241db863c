/* Principled BSDF shading (effects/lit: the shading slot's filler, for Lit objects with a Principled
 * material in the Blender light units), as EEVEE draws it: closure weights from the split-sum table
 * (bsdf_lut: GGX, height-correlated Smith), multiple scattering for metals, each light's GGX highlight
 * over the lobe's albedo (times the reflectance, as EEVEE's LTC lights), the World's uniform colour as
 * irradiance and prefiltered radiance. Push constants: bsdf_params = (metallic, roughness, dielectric F0,
 * IOR); bsdf_tint = (specular tint, transmission), changed per point by the principled_inputs slot (an
 * image's maps). Mirrored in float64 by effects/lit/bsdf.py. */

#include "lighting_lib.glsl"
#include "surface_point.glsl"

/* surface_slots.glsl (included after the fillers' files) */
void slot_principled_inputs(SurfacePoint s, inout vec4 params, inout vec4 tint);

#define BSDF_LUT_SIZE 64
#define BSDF_MIN_COS 1e-4
#define BSDF_PI 3.14159265358979

/* The split sum at (N.V, roughness): x scale, y bias, z the F82-Tint term, w the albedo (x + y). */
vec4 bsdf_table(float n_dot_v, float roughness)
{
  vec2 t = vec2(clamp(roughness, 0.0, 1.0), sqrt(clamp(1.0 - n_dot_v, 0.0, 1.0)));
  return texture(bsdf_lut, (t * float(BSDF_LUT_SIZE - 1) + 0.5) / float(BSDF_LUT_SIZE));
}

vec3 single_scatter(vec3 f0, vec3 f90, vec4 table)
{
  return f0 * table.x + f90 * table.y;
}

/* EEVEE's F_brdf_multi_scatter (its denominator is at least the albedo: > 0). */
vec3 multi_scatter(vec3 f0, vec3 f90, vec4 table)
{
  float lost = 1.0 - (table.x + table.y);
  return single_scatter(f0, f90, table) / (1.0 - lost * (f0 + (f90 - f0) / 21.0));
}

/* EEVEE's dielectric F90: 0 at IOR 1 rising to 1 at ~1.33 (no step at IOR 1). */
float dielectric_f90(float ior)
{
  return (ior < 1.0) ? 1.0 : clamp(2.33 / 0.33 * (ior - 1.0) / (ior + 1.0), 0.0, 1.0);
}

/* The IOR whose F0 is f0, on the side of 1 `ior` is (Specular IOR Level rescales the IOR so). */
float ior_of_f0(float f0, float ior)
{
  float root = sqrt(clamp(f0, 0.0, 0.99));
  float eta = (1.0 + root) / (1.0 - root);
  return (ior < 1.0) ? 1.0 / eta : eta;
}

struct Closures {
  float albedo;       /* the GGX lobe's at the material's roughness (the split sum's scale + bias) */
  vec3 diffuse;       /* the diffuse colour */
  vec3 reflection;    /* the specular reflectance (metal, glass and dielectric layers) */
  vec3 transmittance; /* what the glass lets through */
};

/* A Principled node's closure weights at N.V, as EEVEE layers them: metal, then glass, then the
 * dielectric specular, then the diffuse, each layer taking its share of what is left. */
Closures principled_closures(vec3 base, float n_dot_v, vec4 params, vec4 tints)
{
  float metallic = clamp(params.x, 0.0, 1.0);
  float roughness = clamp(params.y, 0.0, 1.0);
  float ior = params.w;
  vec3 tint = max(tints.rgb, vec3(0.0));
  float transmission = clamp(tints.w, 0.0, 1.0);
  vec4 table = bsdf_table(n_dot_v, roughness);
  Closures c;
  c.albedo = table.w;
  /* metal: F82-Tint, F0 the base colour, F82 the tint */
  vec3 f0 = clamp(base, 0.0, 1.0);
  const float f = 6.0 / 7.0;
  vec3 schlick = mix(f0, vec3(1.0), f * f * f * f * f);
  vec3 metal = multi_scatter(f0, vec3(1.0), table) -
               schlick * (7.0 / (f * f * f * f * f * f)) * (1.0 - min(tint, vec3(1.0))) * table.z;
  c.reflection = metallic * metal;
  float weight = 1.0 - metallic;
  /* glass: its reflection, and what it lets through of the base colour */
  float glass_f0 = (ior - 1.0) / (ior + 1.0);
  vec3 glass = single_scatter(clamp(glass_f0 * glass_f0 * tint, 0.0, 1.0), vec3(dielectric_f90(ior)), table);
  c.reflection += weight * transmission * glass;
  c.transmittance = weight * transmission * base * clamp(1.0 - max(glass.r, max(glass.g, glass.b)), 0.0, 1.0);
  weight *= 1.0 - transmission;
  /* dielectric specular: F0 from the IOR x 2 Specular IOR Level, tinted */
  float level_f0 = clamp(params.z, 0.0, 1.0);
  vec3 dielectric = single_scatter(clamp(level_f0 * tint, 0.0, 1.0), vec3(dielectric_f90(ior_of_f0(level_f0, ior))),
                                   table); /* F0 0 (IOR 1, Specular IOR Level 0): F90 0, none */
  c.reflection += weight * dielectric;
  weight *= clamp(1.0 - max(dielectric.r, max(dielectric.g, dielectric.b)), 0.0, 1.0);
  c.diffuse = weight * base;
  return c;
}

/* GGX alpha^2 widened by a light's angular size (the sine of its angular radius): the lobe convolved
 * with the source, so a mirror still reflects a light of some size. */
float light_alpha2(float roughness, float source)
{
  float a = roughness * roughness;
  return max(a * a + 0.25 * source * source, 1e-7);
}

/* A light's highlight per unit reflectance, for unit irradiance at normal incidence (x pi: our lights'
 * colours are irradiance / pi): GGX x height-correlated Smith x N.L over the lobe's albedo (the
 * material's: one lookup a point, not one a light; a widened lobe's differs only near roughness 0,
 * where both are ~1). n_dot_v: clamped to [BSDF_MIN_COS, 1]. */
float light_specular(vec3 n, vec3 v, vec3 l, float n_dot_v, float roughness, float source, float albedo)
{
  float n_dot_l = dot(n, l);
  if (n_dot_l <= 0.0) {
    return 0.0;
  }
  float n_dot_h = clamp(dot(n, safe_normalize(v + l, n)), 0.0, 1.0);
  float a2 = light_alpha2(roughness, source);
  float t = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
  float d = a2 / max(BSDF_PI * t * t, 1e-30);
  float visibility = 0.5 / max(n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2) +
                               n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2), 1e-30);
  return BSDF_PI * d * visibility * n_dot_l / max(albedo, 1e-4);
}

#include "area_principled_lib.glsl"

/* The World's light: irradiance / pi at normal n, and the radiance reflected along r prefiltered by
 * roughness: the World's harmonics (world_light_lib.glsl) for both; its colour for a uniform World. */
vec3 world_diffuse_light(vec3 n)
{
  return world_ambient(n); /* world_light_lib.glsl: the World's harmonics; its colour for a uniform World */
}
vec3 world_specular_light(vec3 r, float roughness)
{
  /* the World's light around the reflection: exact for a uniform World; a textured World's reflection is
   * its diffuse light there (blurred), named in the warnings (effects/lit: WORLD_REFLECTION) */
  return world_ambient(r);
}

/* The shading slot's filler: the Principled colour of the point. Always true, so the family's Lambert is
 * compiled out (llvmpipe would run both sides of a branch): a material without a Principled BSDF is
 * drawn here with F0 0 (material_uniforms.py: LAMBERT), its diffuse alone, as the Lambert would. */
bool principled_shading(SurfacePoint s, vec3 terms, out vec3 light, out vec3 color)
{
  compute_shadows(s.position, s.normal);
  pass_lights_begin();
  vec3 n = s.normal, v = s.view;
  vec4 params = bsdf_params, tint = bsdf_tint;
  slot_principled_inputs(s, params, tint);
  float roughness = clamp(params.y, 0.0, 1.0);
  float n_dot_v = clamp(dot(n, v), BSDF_MIN_COS, 1.0);
  Closures c = principled_closures(s.base.rgb, n_dot_v, params, tint);
  vec3 diffuse = vec3(0.0), specular = vec3(0.0);
  for (int i = 0; i < SUNS_IN_FRAME; i++) {
    SunLight sun = frame.suns[i];
    float link = sun_link(i);
    float n_dot_l = max(dot(n, sun.direction.xyz), 0.0) * link;
    float visible = shadow_visibility(int(sun.direction.w));
    vec3 lit = (n_dot_l * visible) * sun.color.rgb;
    float lobe = light_specular(n, v, sun.direction.xyz, n_dot_v, roughness, sun.specular.w, c.albedo);
    vec3 highlight = (link * visible * lobe) * sun.specular.rgb * c.reflection;
    diffuse += lit;
    specular += highlight;
    pass_light_add(sun.color.w, lit, highlight, n_dot_l * sun.color.rgb);
  }
  for (int k = 0; k < LOCAL_LIGHTS_OF_OBJECT; k++) {
    int i = object_local_light(k);
    LocalLight local = frame.local_lights[i];
    LocalLightAt at = local_light_at(i, s.position);
    vec3 lit = (max(dot(n, at.l), 0.0) * local.extra.z) * at.radiance;
    float lobe = light_specular(n, v, at.l, n_dot_v, roughness, at.angle, c.albedo);
    vec3 highlight = (lobe * local.extra.w) * at.radiance * c.reflection;
    diffuse += lit;
    specular += highlight;
    pass_light_add(local.extra.y, lit, highlight, (max(dot(n, at.l), 0.0) * local.extra.z) * at.unshadowed);
  }
  area_lights_principled(s.position, n, v, n_dot_v, roughness, c, diffuse, specular);
  vec3 world_diffuse = world_diffuse_light(n);
  vec3 world_specular = world_specular_light(reflect(-v, n), roughness) * c.reflection;
  vec3 world_through = world_specular_light(-v, roughness) * c.transmittance; /* the glass's background */
  pass_group_add(float(frame.counts.w), world_diffuse, world_specular + world_through);
  light = diffuse + world_diffuse;
  color = c.diffuse * light + specular + world_specular + world_through + terms;
  color = (frame.counts.y != 0) ? clamp(color, 0.0, 1.0) : clamp(color, 0.0, 1e30);
  return true;
}
