#version 450
#extension GL_GOOGLE_include_directive : require
// One invocation per plane: reach[i] = max_k radii[i, k], the farthest the interpolated boundary gets
// from the centre (linear interpolation never exceeds its samples).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Radii { float radii[]; };  // (P, K)
layout(std430, binding = 1) writeonly buffer Reach { float reach[]; };  // (P)
layout(push_constant) uniform Push {
  uint planes, bins;
} p;

void main() {
  const uint i = global_index();
  if (i >= p.planes) return;
  float m = radii[i * p.bins];
  for (uint k = 1u; k < p.bins; ++k) m = max(m, radii[i * p.bins + k]);
  reach[i] = m;
}
