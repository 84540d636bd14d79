// y = act((x - mean_g) * rstd_g * gamma_c + beta_c + residual) over ROWS rows of one column of W channels
// (W = 4: rgba32f texels, C % 4 == 0; W = 1: r32f). Texel fetches and image stores, not SSBO loads
// (per-lane SSBO addresses are a lane loop on CPU devices), and the per-channel coefficients are read once
// per invocation, not per element. The including .comp defines W, VEC, COMP, OUT_FORMAT and FETCH.
#include "group_norm_push.glsl"
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint ROWS = 8;
layout(constant_id = 2) const bool kResidual = false;
layout(constant_id = 3) const bool kRelu = false;
layout(binding = 0) uniform samplerBuffer x;  // (rows, C)
layout(std430, binding = 1) readonly buffer Stats { vec2 stats[]; };
layout(std430, binding = 2) readonly buffer Gamma { float gamma[]; };
layout(std430, binding = 3) readonly buffer Beta { float beta[]; };
layout(binding = 4) uniform samplerBuffer residual;  // (rows, C); any buffer when !kResidual
layout(binding = 5, OUT_FORMAT) uniform writeonly imageBuffer y;
void main() {
  const uint cols = p.channels / W, blocks = (p.rows + ROWS - 1) / ROWS;
  const uint i = global_index();
  if (i >= cols * blocks) return;
  const uint block = i / cols, col = i - block * cols, cg = p.channels / p.groups;
  VEC mean, scale, shift;
  [[unroll]] for (uint j = 0; j < W; ++j) {
    const uint c = col * W + j;
    const vec2 st = stats[c / cg];
    COMP(mean, j) = st.x;
    COMP(scale, j) = st.y * gamma[c];
    COMP(shift, j) = beta[c];
  }
  const uint r0 = block * ROWS, r1 = min(r0 + ROWS, p.rows);
  for (uint r = r0; r < r1; ++r) {
    const int t = int(r * cols + col);
    VEC v = (FETCH(x, t) - mean) * scale + shift;
    if (kResidual) v += FETCH(residual, t);
    if (kRelu) v = max(v, VEC(0.0));
    imageStore(y, t, vec4(v));
  }
}
