#version 450
#extension GL_GOOGLE_include_directive : require
// Unfused path: lse = max_j s_j - log max_j p_j per row (the largest probability is exp(0) / sum, so this is
// log sum_j exp(s_j)).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform samplerBuffer score_max;  // r32f (Nq)
layout(binding = 1) uniform samplerBuffer prob_max;   // r32f (Nq)
layout(std430, binding = 2) writeonly buffer Lse { float lse[]; };  // (heads, Nq)
layout(push_constant) uniform Push {
  uint nq, head;
} p;

void main() {
  const uint i = global_index();
  if (i >= p.nq) return;
  lse[p.head * p.nq + i] = texelFetch(score_max, int(i)).x - log(texelFetch(prob_max, int(i)).x);
}
