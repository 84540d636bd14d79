// out[m, c] = src[rows[m], c] for W channels per invocation (W = 4, 2 or 1 floats per texel: whole rows
// of C line up with them): texel fetches and image stores, not per-lane SSBO loads (a lane loop on CPU
// devices), and one row lookup per texel rather than per float. The including .comp defines OUT_FORMAT
// and STORE (rg32f is no core storage format: W = 2 stores two r32f texels).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform samplerBuffer src;                 // (N, C) as C / W texels per row
layout(binding = 1) uniform isamplerBuffer rows;               // r32i, (M)
layout(binding = 2, OUT_FORMAT) uniform writeonly imageBuffer dst;  // (M, C)
layout(push_constant) uniform Push {
  uint count;  // M · C / W texels
  uint cols;   // C / W
} p;
void main() {
  const uint i = global_index();
  if (i >= p.count) return;
  const uint m = i / p.cols, q = i - m * p.cols;
  const int r = texelFetch(rows, int(m)).x;
  STORE(int(i), texelFetch(src, r * int(p.cols) + int(q)));
}
