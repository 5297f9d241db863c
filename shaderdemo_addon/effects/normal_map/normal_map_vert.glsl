/* Normal maps (effects/normal_map), the filler of the vertex-outputs slot: the mesh's MikkTSpace
 * tangent (its `tan` attribute: xyz and the bitangent's sign) to world space by the normal matrix,
 * as EEVEE loads it (ours is the cofactor matrix, whose sign is the determinant's: undone by the
 * object's sign). A batch without tangents reads (0, 0, 0, 1): the fragment keeps the mesh normal. */

void normal_map_tangent_out()
{
  vec3 t = mat3(object_data.normal_matrix) * tan.xyz * object_data.normal_map_object.x;
  float length_t = length(t);
  v_tangent = (length_t > 0.0) ? vec4(t / length_t, tan.w) : vec4(0.0, 0.0, 0.0, 1.0);
}
