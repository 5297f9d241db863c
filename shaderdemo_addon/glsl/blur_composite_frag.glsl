/* Upscale (bilinear) and composite: mix the sharp frame and the blurred one by `strength`. */
void main()
{
  vec2 uv = gl_FragCoord.xy / vec2(textureSize(sharp, 0));
  vec4 blurred = texture(blurred_frame, uv);
  out_color = mix(texelFetch(sharp, ivec2(gl_FragCoord.xy), 0), blurred, strength);
}
