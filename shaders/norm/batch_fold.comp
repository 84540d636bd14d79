#version 450
#extension GL_GOOGLE_include_directive : require
// Folds inference batch norm into the preceding convolution (the network's eval mode), one weight
// element per invocation: with s_c = gamma_c / sqrt(var_c + eps),
//   folded_weight[c, i] = weight[c, i] s_c                  (weight Cout x per, per = n / Cout)
//   folded_bias[c] = (bias_c - mean_c) s_c + beta_c         (written by the invocation of element [c, 0];
//                                                            bias_c = 0 when HAS_BIAS is 0)
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint HAS_BIAS = 0;
layout(std430, binding = 0) readonly buffer W { float weight[]; };
layout(std430, binding = 1) readonly buffer B { float bias[]; };
layout(std430, binding = 2) readonly buffer G { float gamma[]; };
layout(std430, binding = 3) readonly buffer Be { float beta[]; };
layout(std430, binding = 4) readonly buffer M { float mean[]; };
layout(std430, binding = 5) readonly buffer V { float var[]; };
layout(std430, binding = 6) writeonly buffer FW { float folded_weight[]; };
layout(std430, binding = 7) writeonly buffer FB { float folded_bias[]; };
layout(push_constant) uniform Push { uint n, per; float eps; } p;
void main() {
  uint e = global_index();
  if (e >= p.n) return;
  uint c = e / p.per;
  float s = gamma[c] / sqrt(var[c] + p.eps);
  folded_weight[e] = weight[e] * s;
  if (e == c * p.per) folded_bias[c] = ((HAS_BIAS == 1u ? bias[c] : 0.0) - mean[c]) * s + beta[c];
}
