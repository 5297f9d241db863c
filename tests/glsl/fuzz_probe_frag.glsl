void main()
{
  out_first = probe_first;
  out_second = probe_second;
}
