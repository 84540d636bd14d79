#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Depthwise convolution (groups == Cin == Cout), fused bias and activation:
//   y[n, oy, ox, c] = act(b[c] + sum over (ky, kx) of x[n, oy s - pad + ky, ox s - pad + kx, c] w[c, ky, kx])
// One invocation per W consecutive channels (W = 4: rgba32f texels, when C % 4 == 0) of OX consecutive
// output pixels of a row: each input texel it reads feeds every output of the OX whose taps cover it, and
// each weight texel (tap-major, k x k x C: depthwise_taps, one fetch per tap for 4 channels) is read once
// per row of taps, where one output per invocation fetched both for every tap. The bias is r32f.
#include "activation.glsl"
#include "conv_push.glsl"
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint W = 4;
layout(constant_id = 2) const uint ACT = 0;
layout(constant_id = 3) const bool HAS_BIAS = true;
layout(constant_id = 4) const uint OX = 4;  // output pixels along x per invocation
const uint SPAN = (OX - 1u) * CV_STRIDE + CV_K;  // input columns they read
layout(binding = 0) uniform samplerBuffer x_t;  // rgba32f (W = 4) or r32f
layout(binding = 1) uniform samplerBuffer w_t;  // rgba32f (W = 4) or r32f, k x k x C
layout(binding = 2) uniform samplerBuffer b_t;  // r32f (the weight when there is no bias)
layout(std430, binding = 3) writeonly buffer Y4 { vec4 y4[]; };
layout(std430, binding = 4) writeonly buffer Y1 { float y1[]; };
void main() {
  const uint i = global_index();
  if (i >= p.total) return;
  const uint cq = CV_COUT / W, oxq = (CV_WO + OX - 1u) / OX;
  const uint c = i % cq, m = i / cq;
  const uint ox0 = (m % oxq) * OX, t = m / oxq, oy = t % CV_HO, n = t / CV_HO;
  vec4 bias = vec4(0.0);
  if (HAS_BIAS) {
    const int c0 = int(c * W);
    bias.x = texelFetch(b_t, c0).x;
    if (W == 4u) bias.yzw = vec3(texelFetch(b_t, c0 + 1).x, texelFetch(b_t, c0 + 2).x, texelFetch(b_t, c0 + 3).x);
  }
  vec4 acc[OX];
  [[unroll]] for (uint j = 0u; j < OX; ++j) acc[j] = bias;
  const int ix0 = int(ox0 * CV_STRIDE) - int(CV_PAD);
  for (uint ky = 0u; ky < CV_K; ++ky) {
    const int iy = int(oy * CV_STRIDE + ky) - int(CV_PAD);
    if (iy < 0 || iy >= int(CV_H)) continue;
    vec4 wrow[CV_K];
    [[unroll]] for (uint kx = 0u; kx < CV_K; ++kx) wrow[kx] = texelFetch(w_t, int((ky * CV_K + kx) * cq + c));
    const uint row = (n * CV_H + uint(iy)) * CV_W;
    [[unroll]] for (uint col = 0u; col < SPAN; ++col) {
      const int ix = ix0 + int(col);
      if (ix < 0 || ix >= int(CV_W)) continue;
      const vec4 xv = texelFetch(x_t, int((row + uint(ix)) * cq + c));
      [[unroll]] for (uint j = 0u; j < OX; ++j) {
        const int kx = int(col) - int(j * CV_STRIDE);  // constant once unrolled
        if (kx >= 0 && kx < int(CV_K)) acc[j] += xv * wrow[kx];
      }
    }
  }
  const uint out0 = (t * CV_WO + ox0) * cq + c;
  [[unroll]] for (uint j = 0u; j < OX; ++j) {
    if (ox0 + j >= CV_WO) break;
    const vec4 a = acc[j];
    if (W == 4u)
      y4[out0 + j * cq] = vec4(apply_activation(a.x, ACT), apply_activation(a.y, ACT), apply_activation(a.z, ACT),
                               apply_activation(a.w, ACT));
    else
      y1[out0 + j * cq] = apply_activation(a.x, ACT);
  }
}
