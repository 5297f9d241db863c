/* What a surface family's fragment stage knows of the point it shades, handed to the slots'
 * fillers (surface_slots.glsl). A filler's GLSL file includes this one. */
struct SurfacePoint {
  vec3 position; /* world */
  vec3 normal;   /* the shading normal: unit, on the viewer's side of a two-sided mesh */
  vec3 view;     /* unit, from the point towards the viewer */
  vec4 base;     /* the material's colour and alpha */
};
