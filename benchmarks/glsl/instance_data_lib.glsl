/* bench_instance_data.py: an instance's block (model, normal matrix, model-view-projection, then effect
 * vec4s) read from a uniform chunk or from a row of an RGBA32F texture (FROM_TEXTURE). */
#ifdef FROM_TEXTURE
vec4 block_vec4(int instance, int k)
{
  return texelFetch(instance_data, ivec2(k, instance), 0);
}
#else
vec4 block_vec4(int instance, int k)
{
  return chunk.blocks[instance].v[k];
}
#endif


mat4 block_mat4(int instance, int k)
{
  return mat4(block_vec4(instance, k), block_vec4(instance, k + 1), block_vec4(instance, k + 2),
              block_vec4(instance, k + 3));
}
