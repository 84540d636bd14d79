#version 450
#extension GL_GOOGLE_include_directive : require
// Backward of volume/repeat_children: d_parent[m, c] (+)= sum over o = 0..7 of d_child[8m + o, c], in that
// fixed order (deterministic, no atomics). One invocation per element of d_parent.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer DChild { float d_child[]; };  // (8M, C)
layout(std430, binding = 1) buffer DParent { float d_parent[]; };         // (M, C)
layout(push_constant) uniform Push {
  uint count;  // M · C
  uint channels;
  uint accumulate;
} p;
void main() {
  const uint i = global_index();
  if (i >= p.count) return;
  const uint m = i / p.channels, c = i - m * p.channels;
  const uint base = 8u * m * p.channels + c;
  float s = 0.0;
  for (uint o = 0u; o < 8u; ++o) s += d_child[base + o * p.channels];
  d_parent[i] = p.accumulate != 0u ? d_parent[i] + s : s;
}
