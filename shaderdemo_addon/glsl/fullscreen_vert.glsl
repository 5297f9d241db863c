/* One triangle that covers the target: pos is (-1,-1), (3,-1), (-1,3). */
void main()
{
  gl_Position = vec4(pos, 0.0, 1.0);
}
