#version 450
#extension GL_GOOGLE_include_directive : require
// Unfused path: one head's columns. Split: dst (N, D) = src[:, h*D .. h*D+D) of src (N, C). Merge:
// dst[:, h*D .. h*D+D) of dst (N, C) (+)= src (N, D).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool MERGE = false;
layout(constant_id = 2) const bool ACCUMULATE = false;
layout(binding = 0) uniform samplerBuffer src;
layout(std430, binding = 1) buffer Dst { float dst[]; };
layout(push_constant) uniform Push {
  uint n, c, d, h;
} p;

void main() {
  const uint e = global_index();
  if (e >= p.n * p.d) return;
  const uint r = e / p.d, x = e - r * p.d, wide = r * p.c + p.h * p.d + x;
  if (MERGE) {
    const float s = texelFetch(src, int(e)).x;
    dst[wide] = ACCUMULATE ? dst[wide] + s : s;
  } else {
    dst[e] = texelFetch(src, int(wide)).x;
  }
}
