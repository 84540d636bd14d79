#version 450
#extension GL_GOOGLE_include_directive : require
// dst[rows[m], c] += src[m, c]: the backward of gather_rows. The caller guarantees distinct rows, so no
// two invocations write one element (no atomics, deterministic); rows outside [0, dst_rows) are skipped.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Src { float src[]; };
layout(std430, binding = 1) readonly buffer Rows { int rows[]; };
layout(std430, binding = 2) buffer Dst { float dst[]; };
layout(push_constant) uniform Push {
  uint count;  // M · C
  uint channels;
  uint dst_rows;
} p;
void main() {
  const uint idx = global_index();
  if (idx >= p.count) return;
  const uint m = idx / p.channels, c = idx - m * p.channels;
  const int r = rows[m];
  if (r < 0 || uint(r) >= p.dst_rows) return;
  const uint at = uint(r) * p.channels + c;
  dst[at] += src[idx];
}
