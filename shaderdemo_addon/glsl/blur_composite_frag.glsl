/* Upscale (one bilinear fetch) and composite: mix the sharp frame and the blurred one by
 * `strength`. At strength 1 the sharp frame is not read at all. */
void main()
{
  vec4 blurred = texture(blurred_frame, gl_FragCoord.xy * inverse_size);
  if (strength >= 1.0) {
    out_color = blurred;
    return;
  }
  out_color = mix(texelFetch(sharp, ivec2(gl_FragCoord.xy), 0), blurred, strength);
}
