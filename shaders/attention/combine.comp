#version 450
#extension GL_GOOGLE_include_directive : require
// Combines the fused forward's chunk partials in chunk order, one invocation per (head, query, quad of 4
// dims): M = max_c m_c, w_c = exp(m_c - M), out = sum_c w_c acc_c / sum_c w_c l_c, lse = M + log sum_c w_c l_c
// (written by the quad-0 invocation).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform samplerBuffer part_ml;   // rg32f (chunks, heads, Nq)
layout(binding = 1) uniform samplerBuffer part_acc;  // rgba32f (chunks, heads, Nq, D/4)
layout(std430, binding = 2) writeonly buffer Out { vec4 out_values[]; };  // (Nq, C/4)
layout(std430, binding = 3) writeonly buffer Lse { float lse[]; };        // (heads, Nq)
layout(push_constant) uniform Push {
  uint nq, heads, d4, chunks;
} p;

void main() {
  const uint e = global_index();
  const uint rows = p.heads * p.nq;
  if (e >= rows * p.d4) return;
  const uint row = e / p.d4, d = e - row * p.d4, h = row / p.nq, i = row - h * p.nq;
  float big = -3.0e38;
  for (uint c = 0u; c < p.chunks; ++c) big = max(big, texelFetch(part_ml, int(c * rows + row)).x);
  float l = 0.0;
  vec4 acc = vec4(0.0);
  for (uint c = 0u; c < p.chunks; ++c) {
    const vec2 ml = texelFetch(part_ml, int(c * rows + row)).xy;
    const float w = exp(ml.x - big);
    l += w * ml.y;
    acc += w * texelFetch(part_acc, int((c * rows + row) * p.d4 + d));
  }
  out_values[(i * p.heads + h) * p.d4 + d] = acc / l;
  if (d == 0u) lse[row] = big + log(l);
}
