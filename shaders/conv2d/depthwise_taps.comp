#version 450
#extension GL_GOOGLE_include_directive : require
// The depthwise weight tap-major for depthwise / depthwise_dx: wt[ky, kx, c] = w[c, ky, kx], so that the
// weights of 4 consecutive channels at one tap are one rgba32f texel (one fetch per tap, not four
// scalar gathers). One element per invocation.
#include "conv_push.glsl"
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform samplerBuffer w_t;  // r32f, C x k x k
layout(std430, binding = 1) writeonly buffer WT { float wt[]; };
void main() {
  const uint i = global_index();
  if (i >= p.total) return;
  const uint c = i % CV_COUT, tap = i / CV_COUT;
  wt[i] = texelFetch(w_t, int(c * CV_K * CV_K + tap)).x;
}
