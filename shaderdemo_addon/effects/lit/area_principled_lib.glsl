/* Area lights in the Principled shading (principled_lib.glsl includes it after light_specular): each one's
 * diffuse light and its GGX highlight, the lobe at the representative point normalised by
 * (alpha / (alpha + size / 2))^2 (Karis 2013) mixed with the lobe widened by the light's size towards its
 * centre, by the widened lobe's share that is the lobe's own (area_light_lib.glsl: area_light_at).
 * Mirrored in float64 by effects/lit/principled_reference.py. */

void area_lights_principled(vec3 p, vec3 n, vec3 v, float n_dot_v, float roughness, Closures c, inout vec3 diffuse,
                            inout vec3 specular)
{
  for (int j = 0; j < AREA_LIGHTS_IN_FRAME; j++) {
    LocalLight area = frame.local_lights[AREA_FIRST + j];
    AreaLightAt at = area_light_at(AREA_FIRST + j, p, n, reflect(-v, n));
    float a2 = light_alpha2(roughness, 0.0), own = a2 / light_alpha2(roughness, at.angle);
    float karis = a2 / ((sqrt(a2) + 0.5 * at.angle) * (sqrt(a2) + 0.5 * at.angle));
    float lobe = mix(karis * light_specular(n, v, at.l, n_dot_v, roughness, 0.0, c.albedo),
                     light_specular(n, v, at.centre, n_dot_v, roughness, at.angle, c.albedo), own);
    vec3 highlight = (lobe * area.extra.w) * at.radiance * c.reflection;
    diffuse += area.extra.z * at.diffuse;
    specular += highlight;
    pass_light_add(area.extra.y, area.extra.z * at.diffuse, highlight, area.extra.z * at.unshadowed);
  }
}
