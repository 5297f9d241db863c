/* One triangle that covers the target: pos is (-1,-1), (3,-1), (-1,3). */
void main()
{
#ifdef FULLSCREEN_AT_NEAR_PLANE
  gl_Position = vec4(pos, -1.0, 1.0); /* depth 0: every later depth-tested fragment there fails */
#else
  gl_Position = vec4(pos, 0.0, 1.0);
#endif
}
