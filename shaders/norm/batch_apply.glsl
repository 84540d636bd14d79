// y = act(gamma_c (x - mean_c) rstd_c + beta_c) over x (M x C), one BN_T per invocation: the
// normalisation and its activation in one pass (ACT none: the plain batch norm).
#include "bn_common.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer X { BN_T x[]; };
layout(std430, binding = 1) readonly buffer Stats { BN_T stats[]; };
layout(std430, binding = 2) readonly buffer G { BN_T gamma[]; };
layout(std430, binding = 3) readonly buffer B { BN_T beta[]; };
layout(std430, binding = 4) writeonly buffer Y { BN_T y[]; };
// n, cv: element and channel counts in units of BN_T.
layout(push_constant) uniform Push { uint n, cv; } p;
void main() {
  uint e = global_index();
  if (e >= p.n) return;
  uint g = e % p.cv;
  y[e] = bn_act(gamma[g] * ((x[e] - stats[g]) * stats[p.cv + g]) + beta[g]);
}
