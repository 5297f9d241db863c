/* Upscale (one bilinear fetch) and composite: mix the sharp frame and the blurred one by
 * `strength`. FULL_STRENGTH (compile-time): the output is the upscaled blur, and the sharp
 * frame is not read at all (llvmpipe runs both sides of a run-time branch). */
void main()
{
  vec4 blurred = texture(blurred_frame, gl_FragCoord.xy * inverse_size);
#ifdef FULL_STRENGTH
  out_color = blurred;
#else
  out_color = mix(texelFetch(sharp, ivec2(gl_FragCoord.xy), 0), blurred, strength);
#endif
}
