#version 450
#extension GL_GOOGLE_include_directive : require
// dx_r (+)= −dloss · s_r · dc_r/dx_r / rows, one invocation per row. With n_x = max(|x|, eps),
// n_t = max(|t|, eps): dc/dx = t / (n_x n_t) − c x / |x|² where |x| >= eps, t / (eps n_t) below (n_x is
// then the constant eps). s_r = sign(c_r) (0 at c = 0: a subgradient) when absolute, else 1.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint ABSOLUTE = 1u;
layout(std430, binding = 0) readonly buffer X { float x[]; };
layout(std430, binding = 1) readonly buffer T { float t[]; };
layout(std430, binding = 2) readonly buffer DLoss { float dloss[]; };
layout(std430, binding = 3) buffer DX { float dx[]; };
layout(push_constant) uniform Push { uint rows; uint cols; uint accumulate; float eps; } p;
void main() {
  const uint r = global_index();
  if (r >= p.rows) return;
  float xt = 0.0, xx = 0.0, tt = 0.0;
  for (uint c = 0u; c < p.cols; ++c) {
    const float a = x[r * p.cols + c], b = t[r * p.cols + c];
    xt += a * b;
    xx += a * a;
    tt += b * b;
  }
  const float norm_x = sqrt(xx), nx = max(norm_x, p.eps), nt = max(sqrt(tt), p.eps);
  const float cosine = xt / (nx * nt);
  const float s = ABSOLUTE != 0u ? sign(cosine) : 1.0;
  const float scale = -dloss[0] * s / float(p.rows);
  const float radial = norm_x >= p.eps ? cosine / xx : 0.0;
  for (uint c = 0u; c < p.cols; ++c) {
    const uint i = r * p.cols + c;
    const float g = scale * (t[i] / (nx * nt) - radial * x[i]);
    dx[i] = p.accumulate != 0u ? dx[i] + g : g;
  }
}
