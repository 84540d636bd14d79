// Batch-statistics backward to x, one channel group (BN_T) over ROWS rows per invocation (as
// batch_apply.glsl), with S1 = sum dh and S2 = sum dh (x - mean)
// per channel (batch_finalize MODE 2), xhat = (x - mean) rstd and dh = dy act'(gamma xhat + beta) (the
// fused activation's mask, recomputed as batch_stats MODE 1 does):
//   dx = gamma rstd (dh - S1 / M - xhat rstd S2 / M), added to dx when p.accumulate.
// BN_VEC4: accumulation is the specialization constant ACCUMULATE (dx's contents bound again as
// dx_in), so that overwriting does not read dx (CPU devices run both sides of a push-constant branch).
#include "bn_common.glsl"
layout(local_size_x_id = 0) in;
#ifdef BN_VEC4
layout(constant_id = 3) const bool ACCUMULATE = false;
layout(binding = 0) uniform samplerBuffer x_texels;
layout(binding = 1) uniform samplerBuffer dy_texels;
layout(binding = 6, rgba32f) uniform writeonly imageBuffer dx_texels;
layout(binding = 7) uniform samplerBuffer dx_in;  // dx's contents (ACCUMULATE), else any buffer
#define BN_LOAD_X(e) texelFetch(x_texels, int(e))
#define BN_LOAD_DY(e) texelFetch(dy_texels, int(e))
#else
layout(std430, binding = 0) readonly buffer X { BN_T x[]; };
layout(std430, binding = 1) readonly buffer DY { BN_T dy[]; };
layout(std430, binding = 6) buffer DX { BN_T dx[]; };
#define BN_LOAD_X(e) x[e]
#define BN_LOAD_DY(e) dy[e]
#endif
layout(std430, binding = 2) readonly buffer Stats { BN_T stats[]; };
layout(std430, binding = 3) readonly buffer S { BN_T sums[]; };
layout(std430, binding = 4) readonly buffer G { BN_T gamma[]; };
layout(std430, binding = 5) readonly buffer B { BN_T beta[]; };
layout(constant_id = 2) const uint ROWS = 16;
// m rows, cv channels in units of BN_T, blocks = ceil(m / ROWS).
layout(push_constant) uniform Push { uint m, cv, blocks, accumulate; } p;
void main() {
  uint id = global_index();
  if (id >= p.blocks * p.cv) return;
  uint g = id % p.cv;
  uint r0 = (id / p.cv) * ROWS;
  uint r1 = min(r0 + ROWS, p.m);
  BN_T mean = stats[g], rstd = stats[p.cv + g], ga = gamma[g], be = ACT != ACT_NONE ? beta[g] : BN_T(0.0);
  float inv_m = 1.0 / float(p.m);
  BN_T s1 = sums[g] * inv_m, s2 = rstd * sums[p.cv + g] * inv_m, scale = ga * rstd;
  for (uint r = r0; r < r1; ++r) {
    uint e = r * p.cv + g;
    BN_T xhat = (BN_LOAD_X(e) - mean) * rstd;
    BN_T d = BN_LOAD_DY(e);
    if (ACT != ACT_NONE) d *= bn_act_grad(ga * xhat + be);
    BN_T v = scale * (d - s1 - xhat * s2);
#ifdef BN_VEC4
    if (ACCUMULATE) v += texelFetch(dx_in, int(e));
    imageStore(dx_texels, int(e), v);
#else
    dx[e] = p.accumulate != 0u ? dx[e] + v : v;
#endif
  }
}
