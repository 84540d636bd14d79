// One invocation per row: with g = gamma dy and xhat = (v - mean) rstd,
//   dv = rstd (g - mean_c(g) - xhat mean_c(g xhat)),
// written (or added) to dx and, for the residual form, also to dresidual (v = x + residual).
#include "layer_norm_common.glsl"
layout(constant_id = 2) const bool kAccumulateDx = false;
layout(constant_id = 3) const bool kWantDres = false;
layout(constant_id = 4) const bool kAccumulateDres = false;
layout(binding = 2) uniform samplerBuffer gamma;
layout(binding = 3) uniform samplerBuffer dy;
layout(binding = 4) uniform samplerBuffer mean_in;  // r32f (rows)
layout(binding = 5) uniform samplerBuffer rstd_in;
layout(binding = 6, OUT_FORMAT) uniform imageBuffer dx;
layout(binding = 7, OUT_FORMAT) uniform imageBuffer dres;  // any buffer when !kWantDres
void main() {
  const uint r = global_index();
  if (r >= p.rows) return;
  const int base = int(r * p.cols);
  const float mean = texelFetch(mean_in, int(r)).x, rstd = texelFetch(rstd_in, int(r)).x;
  VEC a = VEC(0.0), b = VEC(0.0);
  for (int q = 0; q < int(p.cols); ++q) {
    const VEC g = FETCH(gamma, q) * FETCH(dy, base + q);
    a += g;
    b += g * ((load(base + q) - mean) * rstd);
  }
  const float ma = hsum(a) / float(p.channels), mb = hsum(b) / float(p.channels);
  for (int q = 0; q < int(p.cols); ++q) {
    const int t = base + q;
    const VEC g = FETCH(gamma, q) * FETCH(dy, t);
    const VEC v = rstd * (g - ma - (load(t) - mean) * rstd * mb);
    imageStore(dx, t, vec4(kAccumulateDx ? LOAD(dx, t) + v : v));
    if (kWantDres) imageStore(dres, t, vec4(kAccumulateDres ? LOAD(dres, t) + v : v));
  }
}
