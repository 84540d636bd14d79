// y = act(gamma_c (x - mean_c) rstd_c + beta_c) over x (M x C): the normalisation and its activation in
// one pass (ACT none: the plain batch norm). One channel group (BN_T) over ROWS consecutive rows per
// invocation; neighbouring invocations take neighbouring groups of the same rows (contiguous reads), and
// the per-channel values and the index division are paid once per ROWS rows (llvmpipe gathers them and
// has no vector integer division).
#include "bn_common.glsl"
layout(local_size_x_id = 0) in;
#ifdef BN_VEC4
layout(binding = 0) uniform samplerBuffer x_texels;
layout(binding = 4, rgba32f) uniform writeonly imageBuffer y_texels;
#define BN_LOAD_X(e) texelFetch(x_texels, int(e))
#define BN_STORE_Y(e, v) imageStore(y_texels, int(e), v)
#else
layout(std430, binding = 0) readonly buffer X { BN_T x[]; };
layout(std430, binding = 4) writeonly buffer Y { BN_T y[]; };
#define BN_LOAD_X(e) x[e]
#define BN_STORE_Y(e, v) y[e] = (v)
#endif
layout(std430, binding = 1) readonly buffer Stats { BN_T stats[]; };
layout(std430, binding = 2) readonly buffer G { BN_T gamma[]; };
layout(std430, binding = 3) readonly buffer B { BN_T beta[]; };
layout(constant_id = 2) const uint ROWS = 16;
// m rows, cv channels in units of BN_T, blocks = ceil(m / ROWS).
layout(push_constant) uniform Push { uint m, cv, blocks; } p;
void main() {
  uint id = global_index();
  if (id >= p.blocks * p.cv) return;
  uint g = id % p.cv;
  uint r0 = (id / p.cv) * ROWS;
  uint r1 = min(r0 + ROWS, p.m);
  BN_T mean = stats[g], rstd = stats[p.cv + g], ga = gamma[g], be = beta[g];
  for (uint r = r0; r < r1; ++r) {
    uint e = r * p.cv + g;
    BN_STORE_Y(e, bn_act(ga * ((BN_LOAD_X(e) - mean) * rstd) + be));
  }
}
