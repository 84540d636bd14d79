#version 450
#extension GL_GOOGLE_include_directive : require
// stats_partial for C % 4 == 0 with x as rgba32f texels: one invocation per (chunk, 4 channels), the
// invocations of a chunk side by side, so the lanes fetch neighbouring texels (stats_partial's per-lane SSBO
// loads are a lane loop on CPU devices). The same two passes per chunk, the same (sum, M2) partials.
#include "group_norm_push.glsl"
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint CHUNK = 256;
layout(binding = 0) uniform samplerBuffer x;  // (rows, C / 4) rgba32f
layout(std430, binding = 1) writeonly buffer Part { vec2 part[]; };  // (chunks, C): (sum, M2)
void main() {
  const uint cols = p.channels / 4, i = global_index();
  if (i >= cols * p.chunks) return;
  const uint chunk = i / cols, col = i - chunk * cols;
  const uint r0 = chunk * CHUNK, r1 = min(r0 + CHUNK, p.rows);
  vec4 s = vec4(0.0);
  for (uint r = r0; r < r1; ++r) s += texelFetch(x, int(r * cols + col));
  const vec4 mean = s / float(r1 - r0);
  vec4 m2 = vec4(0.0);
  for (uint r = r0; r < r1; ++r) {
    const vec4 d = texelFetch(x, int(r * cols + col)) - mean;
    m2 += d * d;
  }
  const uint o = chunk * p.channels + 4 * col;
  part[o] = vec2(s.x, m2.x);
  part[o + 1] = vec2(s.y, m2.y);
  part[o + 2] = vec2(s.z, m2.z);
  part[o + 3] = vec2(s.w, m2.w);
}
