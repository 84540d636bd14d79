#version 450
#extension GL_GOOGLE_include_directive : require
// backward_apply on rgba32f texels (C % 4 == 0): dx = rstd_g (gamma_c dy - k_g.x - xhat k_g.y), xhat = (x -
// mean_g) rstd_g, over ROWS rows of one column of 4 channels, the per-channel coefficients read once per
// invocation and not per element (backward_apply divides by the push-constant channel count for every
// element, a per-lane loop on CPU devices). ACCUMULATE adds to dx; a specialization constant, so that
// overwriting does not read dx (both sides of a push-constant branch run on CPU devices).
#include "group_norm_push.glsl"
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint ROWS = 8;
layout(constant_id = 2) const bool ACCUMULATE = false;
layout(binding = 0) uniform samplerBuffer x;   // (rows, C / 4) rgba32f
layout(binding = 1) uniform samplerBuffer dy;  // (rows, C / 4) rgba32f
layout(std430, binding = 2) readonly buffer Stats { vec2 stats[]; };
layout(std430, binding = 3) readonly buffer Gamma { float gamma[]; };
layout(std430, binding = 4) readonly buffer Coef { vec2 coef[]; };
layout(binding = 5) uniform samplerBuffer dx_in;  // dx's contents (ACCUMULATE), else any buffer
layout(binding = 6, rgba32f) uniform writeonly imageBuffer dx;
void main() {
  const uint cols = p.channels / 4, blocks = (p.rows + ROWS - 1) / ROWS;
  const uint i = global_index();
  if (i >= cols * blocks) return;
  const uint block = i / cols, col = i - block * cols, cg = p.channels / p.groups;
  vec4 mean, rstd, gam, kx, ky;
  for (uint j = 0u; j < 4u; ++j) {
    const uint c = 4u * col + j, g = c / cg;
    const vec2 st = stats[g], k = coef[g];
    mean[j] = st.x;
    rstd[j] = st.y;
    gam[j] = gamma[c];
    kx[j] = k.x;
    ky[j] = k.y;
  }
  const uint r0 = block * ROWS, r1 = min(r0 + ROWS, p.rows);
  for (uint r = r0; r < r1; ++r) {
    const int t = int(r * cols + col);
    const vec4 xhat = (texelFetch(x, t) - mean) * rstd;
    vec4 v = rstd * (gam * texelFetch(dy, t) - kx - xhat * ky);
    if (ACCUMULATE) v += texelFetch(dx_in, t);
    imageStore(dx, t, v);
  }
}
