#version 450
#extension GL_GOOGLE_include_directive : require
// grad_partial on rgba32f texels (C % 4 == 0): per chunk of CHUNK rows and 4 channels c, the partial sums
//   a_c = sum dy (x - mean_g) rstd_g,   b_c = sum dy
// in row order (as grad_partial, so the sums are the same), read with texel fetches (per-lane SSBO
// addresses are a lane loop on CPU devices).
#include "group_norm_push.glsl"
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint CHUNK = 256;
layout(binding = 0) uniform samplerBuffer x;   // (rows, C / 4) rgba32f
layout(binding = 1) uniform samplerBuffer dy;  // (rows, C / 4) rgba32f
layout(std430, binding = 2) readonly buffer Stats { vec2 stats[]; };
layout(std430, binding = 3) writeonly buffer Part { vec2 part[]; };  // (chunks, C): (a, b)
void main() {
  const uint cols = p.channels / 4, i = global_index();
  if (i >= cols * p.chunks) return;
  const uint chunk = i / cols, col = i - chunk * cols, cg = p.channels / p.groups;
  vec4 mean, rstd;
  for (uint j = 0u; j < 4u; ++j) {
    const vec2 st = stats[(4u * col + j) / cg];
    mean[j] = st.x;
    rstd[j] = st.y;
  }
  const uint r0 = chunk * CHUNK, r1 = min(r0 + CHUNK, p.rows);
  vec4 a = vec4(0.0), b = vec4(0.0);
  for (uint r = r0; r < r1; ++r) {
    const int t = int(r * cols + col);
    const vec4 g = texelFetch(dy, t);
    a += g * (texelFetch(x, t) - mean) * rstd;
    b += g;
  }
  const uint o = chunk * p.channels + 4u * col;
  part[o] = vec2(a.x, b.x);
  part[o + 1u] = vec2(a.y, b.y);
  part[o + 2u] = vec2(a.z, b.z);
  part[o + 3u] = vec2(a.w, b.w);
}
