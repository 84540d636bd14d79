#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// bits[i, w] bit b = logits[i, 32w + b] >= threshold (0 for NaN and for keys at or past Nk).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform samplerBuffer logits;  // r32f (Nq, Nk)
layout(std430, binding = 1) writeonly buffer Bits { uint bits[]; };
layout(push_constant) uniform Push {
  uint nq, nk, words;
  float threshold;
} p;

void main() {
  const uint e = global_index();
  if (e >= p.nq * p.words) return;
  const uint i = e / p.words, w = e - i * p.words;
  uint word = 0u;
  [[unroll]] for (uint b = 0u; b < 32u; ++b) {
    const uint j = 32u * w + b;
    if (j < p.nk && texelFetch(logits, int(i * p.nk + j)).x >= p.threshold) word |= 1u << b;
  }
  bits[e] = word;
}
