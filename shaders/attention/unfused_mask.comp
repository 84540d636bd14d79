#version 450
#extension GL_GOOGLE_include_directive : require
// Unfused path: scores (Nq, Nk) in place, -inf where query i may not attend key j (bit clear and the row
// not open).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform usamplerBuffer mask;       // r32ui (Nq, words)
layout(binding = 1) uniform usamplerBuffer open_rows;  // r32ui (Nq)
layout(std430, binding = 2) buffer Scores { float scores[]; };
layout(push_constant) uniform Push {
  uint nq, nk, words;
} p;

void main() {
  const uint e = global_index();
  if (e >= p.nq * p.nk) return;
  const uint i = e / p.nk, j = e - i * p.nk;
  if (texelFetch(open_rows, int(i)).x != 0u) return;
  if (((texelFetch(mask, int(i * p.words + (j >> 5u))).x >> (j & 31u)) & 1u) == 0u)
    scores[e] = uintBitsToFloat(0xff800000u);
}
