/* A constant colour, alpha included: the wireframe's (alpha 1) and the holdouts' (0, 0, 0, 0). */
void main()
{
  out_color = wire_color;
}
