// dst[rows[m], :] += src[m, :] over texels of W floats (W = 4: rgba32f, C % 4 == 0; W = 1: r32f): texel
// fetches and image load/store rather than per-lane SSBO accesses (a lane loop on CPU devices), one row
// lookup per texel. Distinct rows (the caller's contract): no two invocations touch one texel. Rows outside
// [0, dst_rows) are skipped. The including .comp defines VEC, OUT_FORMAT and LOAD.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform samplerBuffer src;    // (M, C / W)
layout(binding = 1) uniform isamplerBuffer rows;  // r32i, (M)
layout(binding = 2, OUT_FORMAT) uniform imageBuffer dst;  // (N, C / W)
layout(push_constant) uniform Push {
  uint count;  // M · C / W texels
  uint cols;   // C / W
  uint dst_rows;
} p;
void main() {
  const uint i = global_index();
  if (i >= p.count) return;
  const uint m = i / p.cols, q = i - m * p.cols;
  const int r = texelFetch(rows, int(m)).x;
  if (r < 0 || uint(r) >= p.dst_rows) return;
  const int t = r * int(p.cols) + int(q);
  imageStore(dst, t, vec4(LOAD(dst, t) + VEC(texelFetch(src, int(i)))));
}
