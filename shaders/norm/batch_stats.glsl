// Per-chunk statistics of x (M x C, channels last) over a chunk of at most p.rows rows, one (chunk,
// channel group) per invocation; neighbouring invocations take neighbouring channel groups of the same
// rows, so a subgroup reads whole contiguous row segments. part is chunks x 2C (first C, then C).
//   MODE 0 (forward): part[k, c] = mean of the chunk's x, part[k, C + c] = sum (x - chunk mean)^2, from
//     the sums of x - shift over the chunk (shift = its first row: no E[x^2] - E[x]^2 cancellation);
//     batch_finalize combines the chunks in order (Chan et al.'s formula).
//   MODE 1 (backward): with dh = dy act'(h), h = gamma (x - mean) rstd + beta the fused activation's
//     input recomputed from x (dh = dy without one), part[k, c] = sum dh, part[k, C + c] =
//     sum dh (x - mean).
// Loop iterations per invocation: p.rows; the host keeps that below the device's loop limit.
#include "bn_common.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 2) const uint MODE = 0;
#ifdef BN_VEC4
layout(binding = 0) uniform samplerBuffer x_texels;
layout(binding = 1) uniform samplerBuffer dy_texels;  // MODE 1
#define BN_LOAD_X(e) texelFetch(x_texels, int(e))
#define BN_LOAD_DY(e) texelFetch(dy_texels, int(e))
#else
layout(std430, binding = 0) readonly buffer X { BN_T x[]; };
layout(std430, binding = 1) readonly buffer DY { BN_T dy[]; };  // MODE 1
#define BN_LOAD_X(e) x[e]
#define BN_LOAD_DY(e) dy[e]
#endif
layout(std430, binding = 2) readonly buffer Stats { BN_T stats[]; };  // MODE 1: mean, rstd
layout(std430, binding = 3) readonly buffer G { BN_T gamma[]; };      // MODE 1 with ACT
layout(std430, binding = 4) readonly buffer B { BN_T beta[]; };       // MODE 1 with ACT
layout(std430, binding = 5) writeonly buffer Part { BN_T part[]; };
// cv: C in units of BN_T.
layout(push_constant) uniform Push { uint m, cv, chunks, rows; } p;
void main() {
  uint id = global_index();
  if (id >= p.chunks * p.cv) return;
  uint g = id % p.cv;
  uint k = id / p.cv;
  uint r0 = k * p.rows;
  uint r1 = min(r0 + p.rows, p.m);
  BN_T a = BN_T(0.0), b = BN_T(0.0);
  if (MODE == 0u) {
    // Sums of x - shift with the chunk's first row as the shift: one read of the chunk, and no
    // cancellation beyond (shift - mean)^2 / var, a sample's distance from the chunk's mean.
    BN_T shift = BN_LOAD_X(r0 * p.cv + g);
    for (uint r = r0; r < r1; ++r) {
      BN_T d = BN_LOAD_X(r * p.cv + g) - shift;
      a += d;
      b += d * d;
    }
    float n = float(r1 - r0);
    b = max(b - a * a / n, BN_T(0.0));
    a = shift + a / n;
  } else {
    BN_T mean = stats[g], rstd = stats[p.cv + g];
    BN_T ga = ACT != ACT_NONE ? gamma[g] : BN_T(0.0), be = ACT != ACT_NONE ? beta[g] : BN_T(0.0);
    for (uint r = r0; r < r1; ++r) {
      uint e = r * p.cv + g;
      BN_T xm = BN_LOAD_X(e) - mean;
      BN_T d = BN_LOAD_DY(e);
      if (ACT != ACT_NONE) d *= bn_act_grad(ga * (xm * rstd) + be);
      a += d;
      b += d * xm;
    }
  }
  part[k * 2u * p.cv + g] = a;
  part[k * 2u * p.cv + p.cv + g] = b;
}
