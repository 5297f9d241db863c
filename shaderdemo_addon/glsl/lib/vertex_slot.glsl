/* The vertex slot (draw/composition.py): what moves an object's vertices in object space, before
 * its transforms. SLOT_VERTEX holds the calls of the fillers the shader was built with, in registry
 * order, e.g. effects/wave's wave_displace(position, normal); every stage that draws an object's
 * surface, hull, edges or shadow calls it, so they all move alike. */
void slot_vertex(inout vec3 position, inout vec3 normal)
{
#ifdef SLOT_VERTEX
  SLOT_VERTEX
#endif
}

/* A surface variant's vertex stage (lit_vert.glsl), after its own outputs: the fillers' varyings,
 * e.g. effects/normal_map's tangent. No other object stage has them. */
void slot_vertex_outputs()
{
#ifdef SLOT_VERTEX_OUTPUTS
  SLOT_VERTEX_OUTPUTS
#endif
}
