// The 8 mask bits of keys j0 .. j0+7 (j0 a multiple of 8) for query i: bit b = query i may attend key
// j0 + b (all set for an open row). Needs MASKED, mask (r32ui) and open_rows (r32ui) declared.
uint mask_bits(uint i, uint j0) {
  if (!MASKED) return 0xffu;
  if (texelFetch(open_rows, int(i)).x != 0u) return 0xffu;
  return (texelFetch(mask, int(i * p.words + (j0 >> 5u))).x >> (j0 & 31u)) & 0xffu;
}
