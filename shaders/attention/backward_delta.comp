#version 450
#extension GL_GOOGLE_include_directive : require
// delta[h, i] = sum over head h's columns of dout[i] * out[i], one invocation per (head, query).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform samplerBuffer out_values;  // rgba32f (Nq, C/4)
layout(binding = 1) uniform samplerBuffer dout;        // rgba32f (Nq, C/4)
layout(std430, binding = 2) writeonly buffer Delta { float delta[]; };  // (heads, Nq)
layout(push_constant) uniform Push {
  uint nq, heads, d4;
} p;

void main() {
  const uint row = global_index();
  if (row >= p.heads * p.nq) return;
  const uint h = row / p.nq, i = row - h * p.nq;
  float s = 0.0;
  for (uint d = 0u; d < p.d4; ++d) {
    const int t = int((i * p.heads + h) * p.d4 + d);
    s += dot(texelFetch(out_values, t), texelFetch(dout, t));
  }
  delta[row] = s;
}
