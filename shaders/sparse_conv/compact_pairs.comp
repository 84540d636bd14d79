#version 450
#extension GL_GOOGLE_include_directive : require
// The pair list of each (kernel offset k, chunk of ROWS output rows) for the weight gradient:
//   pairs[2 (seg ROWS + t) + (0, 1)] = (i, nbr[k, i]) for the chunk's rows i with a pair, in row order,
// padded with (r0, -1) to a multiple of PAD entries; counts[seg] = the padded count, seg = k * chunks + chunk.
// One invocation per segment: sequential, so the order (and the gradient's summation order) is fixed.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint ROWS = 512;
layout(constant_id = 2) const uint PAD = 4;  // a power of two dividing ROWS
layout(binding = 0) uniform isamplerBuffer nbr;  // r32i (K, n_out): texel fetches, not per-lane SSBO loads
layout(std430, binding = 1) writeonly buffer Pairs { ivec2 pairs[]; };
layout(std430, binding = 2) writeonly buffer Counts { uint counts[]; };
layout(push_constant) uniform Push {
  uint n_out;
  uint kvol;
  uint chunks;
} p;
void main() {
  const uint seg = global_index();
  if (seg >= p.kvol * p.chunks) return;
  const uint k = seg / p.chunks, chunk = seg % p.chunks;
  const uint r0 = chunk * ROWS, r1 = min(r0 + ROWS, p.n_out);
  const uint base = seg * ROWS;
  uint n = 0;
  for (uint i = r0; i < r1; ++i) {
    const int j = texelFetch(nbr, int(k * p.n_out + i)).x;
    if (j < 0) continue;
    pairs[base + n] = ivec2(int(i), j);
    ++n;
  }
  for (; (n & (PAD - 1u)) != 0u; ++n) pairs[base + n] = ivec2(int(r0), -1);
  counts[seg] = n;
}
