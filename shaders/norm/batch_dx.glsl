// Batch-statistics backward to x, one BN_T per invocation, with S1 = sum dh and S2 = sum dh (x - mean)
// per channel (batch_finalize MODE 2), xhat = (x - mean) rstd and dh = dy act'(gamma xhat + beta) (the
// fused activation's mask, recomputed as batch_stats MODE 1 does):
//   dx = gamma rstd (dh - S1 / M - xhat rstd S2 / M), added to dx when p.accumulate.
#include "bn_common.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer X { BN_T x[]; };
layout(std430, binding = 1) readonly buffer DY { BN_T dy[]; };
layout(std430, binding = 2) readonly buffer Stats { BN_T stats[]; };
layout(std430, binding = 3) readonly buffer S { BN_T sums[]; };
layout(std430, binding = 4) readonly buffer G { BN_T gamma[]; };
layout(std430, binding = 5) readonly buffer B { BN_T beta[]; };
layout(std430, binding = 6) buffer DX { BN_T dx[]; };
// n, cv: element and channel counts in units of BN_T; m rows.
layout(push_constant) uniform Push { uint n, cv, m, accumulate; } p;
void main() {
  uint e = global_index();
  if (e >= p.n) return;
  uint g = e % p.cv;
  BN_T rstd = stats[p.cv + g], ga = gamma[g];
  float inv_m = 1.0 / float(p.m);
  BN_T xhat = (x[e] - stats[g]) * rstd;
  BN_T d = dy[e];
  if (ACT != ACT_NONE) d *= bn_act_grad(ga * xhat + beta[g]);
  BN_T v = ga * rstd * (d - sums[g] * inv_m - xhat * rstd * sums[p.cv + g] * inv_m);
  dx[e] = p.accumulate != 0u ? dx[e] + v : v;
}
