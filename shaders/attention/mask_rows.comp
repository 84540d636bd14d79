#version 450
#extension GL_GOOGLE_include_directive : require
// open[i] = 1 where mask row i has no bit set below Nk (the query then attends every key), else 0.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform usamplerBuffer mask;  // r32ui (Nq, words)
layout(std430, binding = 1) writeonly buffer Open { uint open_rows[]; };
layout(push_constant) uniform Push {
  uint nq, nk, words;
} p;

void main() {
  const uint i = global_index();
  if (i >= p.nq) return;
  uint any_bit = 0u;
  for (uint w = 0u; w < p.words; ++w) {
    uint word = texelFetch(mask, int(i * p.words + w)).x;
    const uint valid = p.nk - 32u * w;  // keys of this word below Nk
    if (valid < 32u) word &= (1u << valid) - 1u;
    any_bit |= word;
  }
  open_rows[i] = any_bit == 0u ? 1u : 0u;
}
