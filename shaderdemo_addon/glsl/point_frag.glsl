/* A constant colour, COLOR_VALUE in every channel: two of these are two distinct shaders. */
void main()
{
  color = vec4(COLOR_VALUE);
}
