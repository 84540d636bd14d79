#version 450
#extension GL_GOOGLE_include_directive : require
// dq[i, head h quad d] (+)= scale * sum_c part_dq[c, h, i, d] in chunk order, one invocation per
// (head, query, quad).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool ACCUMULATE = false;
layout(binding = 0) uniform samplerBuffer part_dq;  // rgba32f (chunks, heads, Nq, D/4)
layout(std430, binding = 1) buffer Dq { vec4 dq[]; };  // (Nq, C/4)
layout(push_constant) uniform Push {
  uint nq, heads, d4, chunks;
  float scale;
} p;

void main() {
  const uint e = global_index();
  const uint rows = p.heads * p.nq;
  if (e >= rows * p.d4) return;
  const uint row = e / p.d4, d = e - row * p.d4, h = row / p.nq, i = row - h * p.nq;
  vec4 s = vec4(0.0);
  for (uint c = 0u; c < p.chunks; ++c) s += texelFetch(part_dq, int((c * rows + row) * p.d4 + d));
  const uint o = (i * p.heads + h) * p.d4 + d;
  dq[o] = ACCUMULATE ? dq[o] + p.scale * s : p.scale * s;
}
