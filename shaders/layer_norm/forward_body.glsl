// One invocation per row: the row's mean, then its biased variance from the deviations (two passes, no
// cancellation of a sum of squares), then y = (v - mean) rstd gamma + beta with rstd = 1 / sqrt(var + eps),
// v = x (+ residual). Saves mean and rstd per row for the backward.
#include "layer_norm_common.glsl"
layout(binding = 2) uniform samplerBuffer gamma;     // C / W texels
layout(binding = 3) uniform samplerBuffer beta;
layout(binding = 4, OUT_FORMAT) uniform writeonly imageBuffer y;
layout(binding = 5, r32f) uniform writeonly imageBuffer mean_out;  // (rows)
layout(binding = 6, r32f) uniform writeonly imageBuffer rstd_out;  // (rows)
void main() {
  const uint r = global_index();
  if (r >= p.rows) return;
  const int base = int(r * p.cols);
  const float n = float(p.channels);
  VEC s = VEC(0.0);
  for (int q = 0; q < int(p.cols); ++q) s += load(base + q);
  const float mean = hsum(s) / n;
  VEC m2 = VEC(0.0);
  for (int q = 0; q < int(p.cols); ++q) {
    const VEC d = load(base + q) - mean;
    m2 += d * d;
  }
  const float rstd = inversesqrt(hsum(m2) / n + p.eps);
  for (int q = 0; q < int(p.cols); ++q)
    imageStore(y, base + q, vec4((load(base + q) - mean) * rstd * FETCH(gamma, q) + FETCH(beta, q)));
  imageStore(mean_out, int(r), vec4(mean));
  imageStore(rstd_out, int(r), vec4(rstd));
}
