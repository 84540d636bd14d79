#version 450
#extension GL_GOOGLE_include_directive : require
// Per-channel finalisation of the batch norm, one channel per invocation; part (chunks x 2C, from
// batch_stats) is combined over the chunks in order (deterministic). n_k = rows of chunk k.
//   MODE 0 (training forward): mean = sum n_k mean_k / M, var = (sum M2_k + n_k (mean_k - mean)^2) / M
//     (biased, as torch normalises with; Chan et al.'s combination, no cancellation); stats = (mean,
//     rstd). Flag 1: running_mean = (1 - m) running_mean + m mean, running_var = (1 - m) running_var +
//     m var M / (M - 1) (unbiased, as torch stores). Flag 2: channel 0 adds 1 to count (the module's
//     num_batches_tracked).
//   MODE 1 (inference): stats = (running_mean, rstd of running_var).
//   MODE 2 (backward): sums = (S1, S2) = (sum_k part[k, c], sum_k part[k, C + c]); dgamma = rstd S2
//     (flag 4; flag 16 adds to dgamma), dbeta = S1 (flag 8; flag 32 adds to dbeta).
// rstd = 1 / sqrt(var + eps). Loop iterations: 2 chunks (MODE 0) or chunks (MODE 2).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint MODE = 0;
layout(std430, binding = 0) readonly buffer Part { float part[]; };
layout(std430, binding = 1) buffer RM { float running_mean[]; };
layout(std430, binding = 2) buffer RV { float running_var[]; };
layout(std430, binding = 3) buffer Count { float count[]; };
layout(std430, binding = 4) buffer Stats { float stats[]; };
layout(std430, binding = 5) writeonly buffer Sums { float sums[]; };
layout(std430, binding = 6) buffer DG { float dgamma[]; };
layout(std430, binding = 7) buffer DB { float dbeta[]; };
layout(push_constant) uniform Push { uint m, c, chunks, rows; float eps, momentum; uint flags; } p;
void main() {
  uint ch = global_index();
  if (ch >= p.c) return;
  uint stride = 2u * p.c;
  if (MODE == 2u) {
    float s1 = 0.0, s2 = 0.0;
    for (uint k = 0u; k < p.chunks; ++k) {
      s1 += part[k * stride + ch];
      s2 += part[k * stride + p.c + ch];
    }
    sums[ch] = s1;
    sums[p.c + ch] = s2;
    float dg = stats[p.c + ch] * s2;
    if ((p.flags & 4u) != 0u) dgamma[ch] = (p.flags & 16u) != 0u ? dgamma[ch] + dg : dg;
    if ((p.flags & 8u) != 0u) dbeta[ch] = (p.flags & 32u) != 0u ? dbeta[ch] + s1 : s1;
    return;
  }
  float mean, var;
  if (MODE == 1u) {
    mean = running_mean[ch];
    var = running_var[ch];
  } else {
    mean = 0.0;
    for (uint k = 0u; k < p.chunks; ++k) mean += float(min(p.rows, p.m - k * p.rows)) * part[k * stride + ch];
    mean /= float(p.m);
    float m2 = 0.0;
    for (uint k = 0u; k < p.chunks; ++k) {
      float d = part[k * stride + ch] - mean;
      m2 += part[k * stride + p.c + ch] + float(min(p.rows, p.m - k * p.rows)) * d * d;
    }
    var = m2 / float(p.m);
    if ((p.flags & 1u) != 0u) {
      float unbiased = p.m > 1u ? var * float(p.m) / float(p.m - 1u) : var;
      running_mean[ch] = (1.0 - p.momentum) * running_mean[ch] + p.momentum * mean;
      running_var[ch] = (1.0 - p.momentum) * running_var[ch] + p.momentum * unbiased;
    }
    if ((p.flags & 2u) != 0u && ch == 0u) count[0] += 1.0;
  }
  stats[ch] = mean;
  stats[p.c + ch] = inversesqrt(var + p.eps);
}
