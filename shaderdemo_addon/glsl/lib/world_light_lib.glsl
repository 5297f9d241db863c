/* The World's diffuse light (scene/world_maps.py: diffuse_coefficients, mirrored by
 * diffuse_reference): frame.ambient holds the constant term and frame.world_sh the rest, the
 * harmonics' constants folded in on the CPU; plus the sun EEVEE takes out of a World above its Sun
 * Threshold (frame.world_sun, Lambert, no shadow). A uniform World leaves both zero, so the sum is
 * frame.ambient exactly, as it always was. */

vec3 world_ambient(vec3 n)
{
  vec3 light = frame.ambient.rgb + frame.world_sh[0].rgb * n.y + frame.world_sh[1].rgb * n.z +
               frame.world_sh[2].rgb * n.x + frame.world_sh[3].rgb * (n.x * n.y) +
               frame.world_sh[4].rgb * (n.y * n.z) + frame.world_sh[5].rgb * (3.0 * n.z * n.z - 1.0) +
               frame.world_sh[6].rgb * (n.x * n.z) + frame.world_sh[7].rgb * (n.x * n.x - n.y * n.y);
  light += max(dot(n, frame.world_sun[0].xyz), 0.0) * frame.world_sun[1].rgb;
  return max(light, vec3(0.0));
}
