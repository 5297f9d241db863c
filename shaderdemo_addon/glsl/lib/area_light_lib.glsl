/* Area lights (scene/area_lights.py): frame.local_lights[AREA_FIRST ..] after the spot and point lights.
 * Diffuse: the exact projected solid angle of the shape (a polygon clipped to the horizon: a rectangle,
 * or a 16-gon of the ellipse's area), times the light's colour over its area; a light seen smaller than
 * AREA_SMALL radians is its point-light limit (an ellipse seen under AREA_ELLIPSE_FAR: an 8-gon). The highlight: a representative point (the shape's point
 * nearest the reflected ray) with the lobe widened by the light's size. Mirrored in float64 by
 * effects/local_lights/area.py. */

#ifdef AREA_LIGHT_COUNT
#  define AREA_LIGHTS_IN_FRAME AREA_LIGHT_COUNT
#else
#  define AREA_LIGHTS_IN_FRAME 0
#endif
#define AREA_FIRST min(frame.counts.z, MAX_LOCAL_LIGHTS) /* the frame's spot and point lights */
#define AREA_SMALL 0.02
#define AREA_ELLIPSE_SIDES 16
/* The 16-gon's and the 8-gon's radius over the ellipse's: the same area (sqrt(pi / (n/2 sin(2 pi / n)))). */
#define AREA_ELLIPSE_SCALE 1.0130029
#define AREA_OCTAGON_SCALE 1.0539074
/* An ellipse whose equivalent radius is under this share of its distance: the 8-gon. */
#define AREA_ELLIPSE_FAR 0.25
#define AREA_PI 3.14159265358979

/* The arc from a to b (unit vectors) weighted by its plane's normal along n: twice one edge's share of
 * the projected solid angle. Zero for a degenerate edge (the point on the edge's line). */
float area_edge(vec3 a, vec3 b, vec3 n)
{
  vec3 c = cross(a, b);
  float s = length(c);
  return (s > 1e-12) ? atan(s, dot(a, b)) / s * dot(c, n) : 0.0;
}

/* The light's projected solid angle at p about n: its polygon (the rectangle's corners, or the 16-gon
 * around the ellipse, stepped by a rotation: no trigonometry a vertex) clipped to the horizon
 * (Sutherland-Hodgman with one exit and one entry: the shape is convex), each edge an arc. */
float area_projected_solid_angle(LocalLight light, vec3 p, vec3 n)
{
  bool ellipse = light.area_x.w > 0.5;
  vec3 centre = light.position.xyz - p;
  /* an ellipse seen from afar is as exact as an 8-gon of its area (0.06 %): half the edges */
  bool near = light.position.w >= AREA_ELLIPSE_FAR * length(centre);
  int sides = ellipse ? (near ? AREA_ELLIPSE_SIDES : AREA_ELLIPSE_SIDES / 2) : 4;
  /* (cos, sin) of the step, and the first vertex's coordinates along the half-axes */
  vec2 step = ellipse ? (near ? vec2(0.92387953, 0.38268343) : vec2(0.70710678, 0.70710678)) : vec2(0.0, 1.0);
  vec2 uv = ellipse ? vec2(near ? AREA_ELLIPSE_SCALE : AREA_OCTAGON_SCALE, 0.0) : vec2(1.0, 1.0);
  vec3 a = centre + uv.x * light.area_x.xyz + uv.y * light.area_y.xyz;
  vec3 ua = safe_normalize(a, n);
  float ha = dot(a, n);
  vec3 exit_point = vec3(0.0), entry_point = vec3(0.0);
  bool clipped = false;
  float sum = 0.0;
  for (int k = 1; k <= sides; k++) {
    uv = vec2(uv.x * step.x - uv.y * step.y, uv.x * step.y + uv.y * step.x);
    vec3 b = centre + uv.x * light.area_x.xyz + uv.y * light.area_y.xyz;
    vec3 ub = safe_normalize(b, n);
    float hb = dot(b, n);
    /* the edge's part above the horizon, without branches (llvmpipe would run both sides of each):
     * from a or the crossing to b or the crossing; none when both ends are below */
    vec3 x = safe_normalize(a + (b - a) * (ha / ((ha != hb) ? ha - hb : 1.0)), n);
    bool a_up = ha >= 0.0, b_up = hb >= 0.0;
    float part = area_edge(a_up ? ua : x, b_up ? ub : x, n);
    sum += (a_up || b_up) ? part : 0.0;
    exit_point = (a_up && !b_up) ? x : exit_point;
    entry_point = (!a_up && b_up) ? x : entry_point;
    clipped = clipped || (a_up != b_up);
    a = b;
    ua = ub;
    ha = hb;
  }
  if (clipped) {
    sum += area_edge(exit_point, entry_point, n);
  }
  return abs(0.5 * sum); /* either winding: a mirrored light's (negative scale) is clockwise */
}

/* Where area light i (its index in frame.local_lights) is seen from p with normal n: its diffuse light
 * (N.L included) with and without its shadow; for a highlight along the reflected ray r, the unit vectors
 * to its representative point and to its centre, its light as a point light's (colour / distance^2, for
 * unit N.L), and its angular size (the sine of its equivalent disk's angular radius): what a Principled
 * highlight needs (effects/lit/area_principled_lib.glsl). The representative point is right for a light
 * larger than the lobe (its shape), the centre with the widened lobe for one smaller: mixed, the sphere's
 * mean highlight is within 2.5 % of a brute-force integral over the light at every roughness
 * (tests/effects/test_area_lights.py). */
struct AreaLightAt {
  vec3 diffuse;
  vec3 unshadowed;
  vec3 l;
  vec3 centre;
  vec3 radiance;
  float angle;
};

/* Light linking's receivers of area light j (effects/lit: light_links.w): 1 where it lights this object. */
float area_light_link(int j)
{
  return link_bit(object_data.light_links.w, j & 15);
}

AreaLightAt area_light_at(int i, vec3 p, vec3 n, vec3 r)
{
  LocalLight light = frame.local_lights[i];
  AreaLightAt at;
  vec3 to_light = light.position.xyz - p;
  float d = length(to_light);
  vec3 axis = light.direction.xyz; /* the light shines along it: a point behind its plane gets nothing */
  float height = -dot(to_light, axis);
  float area = max(light.area_y.w, 1e-30);
  float radius = light.position.w;
  float visible = (height > 0.0) ? area_light_link(i - AREA_FIRST) * range_window(d, light.params.x) : 0.0;
  vec3 l_centre = safe_normalize(to_light, -axis);
  float psa;
  if (radius < AREA_SMALL * d) { /* its point-light limit: area x both cosines / d^2 */
    psa = area * max(height / d, 0.0) * max(dot(n, l_centre), 0.0) / (d * d);
  }
  else {
    psa = (height > 0.0) ? area_projected_solid_angle(light, p, n) : 0.0;
  }
  at.unshadowed = light.color.rgb * (visible * psa / area);
  at.diffuse = at.unshadowed * shadow_visibility(int(light.extra.x));
  /* the representative point: where r meets the light's plane (far along r when it does not), clamped
   * into the shape */
  float towards = dot(r, axis);
  vec3 hit = (towards < -1e-4) ? p + r * (height / -towards) : p + r * (1e4 * max(d, radius));
  vec3 local = hit - light.position.xyz;
  vec2 uv = vec2(dot(local, light.area_x.xyz) / max(dot(light.area_x.xyz, light.area_x.xyz), 1e-30),
                 dot(local, light.area_y.xyz) / max(dot(light.area_y.xyz, light.area_y.xyz), 1e-30));
  uv = (light.area_x.w > 0.5) ? uv / max(length(uv), 1.0) : clamp(uv, -1.0, 1.0);
  vec3 to_point = light.position.xyz + uv.x * light.area_x.xyz + uv.y * light.area_y.xyz - p;
  at.l = safe_normalize(to_point, l_centre);
  at.centre = l_centre;
  /* a facing disk of the light's area at its distance: its irradiance (exact for one) */
  float facing = max(height / max(d, 1e-30), 0.0);
  at.radiance = light.color.rgb * (visible * facing / (d * d + area / AREA_PI)) * shadow_visibility(int(light.extra.x));
  at.angle = radius / sqrt(d * d + radius * radius);
  return at;
}

/* The area lights' diffuse (x each one's Diffuse factor) into the Lambert models' sums and the passes;
 * no Blinn-Phong highlight (a Principled material draws their GGX highlight). */
void area_lights_lambert(vec3 n, vec3 p, inout vec3 diffuse)
{
  for (int j = 0; j < AREA_LIGHTS_IN_FRAME; j++) {
    int i = AREA_FIRST + j;
    AreaLightAt at = area_light_at(i, p, n, n);
    float factor = frame.local_lights[i].extra.z;
    diffuse += factor * at.diffuse;
    pass_light_add(frame.local_lights[i].extra.y, factor * at.diffuse, vec3(0.0), factor * at.unshadowed);
  }
}
