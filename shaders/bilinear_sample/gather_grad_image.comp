#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Backward to the image, pass 6 of 6: one invocation per (texel t = (n·H + y)·W + x, group of QG quads
// sharing the list walk) gathers
// dL/dimage = Σ w · dL/dout over the samples whose footprint covers the texel: the cells of corners
// (x - dx, y - dy), dx, dy in {0, 1}, in that fixed order, each in ascending sample order (sorted by
// pass 4), so the result is deterministic. A cell holding more than MAX_CELL samples (the most the
// per-cell sort finishes within the device's loop limit) makes its texels' gradients NaN: a loud
// refusal rather than a silently wrong sum.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool FEATURES_VEC4 = false;
layout(constant_id = 2) const bool ACCUMULATE = false;
layout(constant_id = 3) const uint MAX_CELL = 0xffffffffu;
layout(constant_id = 4) const uint QG = 1;  // quads per invocation
layout(binding = 0) uniform samplerBuffer grad_out;    // (N, P, C)
layout(binding = 1) uniform usamplerBuffer offsets;    // r32ui, cells + 1
layout(binding = 2) uniform usamplerBuffer list;       // r32ui, samples sorted per cell
layout(binding = 3) uniform samplerBuffer entry_frac;  // r32f, 2 per sample (fx, fy)
layout(std430, binding = 4) buffer GradImage { float grad_image[]; };
layout(push_constant) uniform Push {
  uint texels;  // N · H · W
  uint points, height, width, channels, quads, border;
  uint groups;  // ceil(quads / QG)
} p;
#include "taps.glsl"

void main() {
  const uint i = global_index();
  if (i >= p.texels * p.groups) return;
  const uint t = i / p.groups, q0 = (i - t * p.groups) * QG;
  const uint x = t % p.width, ny = t / p.width;
  const uint y = ny % p.height, n = ny / p.height;
  vec4 acc[QG];
  [[unroll]] for (uint g = 0u; g < QG; ++g) acc[g] = vec4(0.0);
  bool overflow = false;
  [[unroll]] for (uint d = 0u; d < 4u; ++d) {
    const uint dx = d & 1u, dy = d >> 1;
    const uint cell = (n * (p.height + 1u) + y + 1u - dy) * (p.width + 1u) + x + 1u - dx;
    const uint begin = texelFetch(offsets, int(cell)).r, end = texelFetch(offsets, int(cell + 1u)).r;
    if (end - begin > MAX_CELL) {
      overflow = true;
      continue;
    }
    for (uint k = begin; k < end; ++k) {
      const uint e = texelFetch(list, int(k)).r;
      const vec2 f = vec2(texelFetch(entry_frac, int(2u * e)).r, texelFetch(entry_frac, int(2u * e + 1u)).r);
      const float w = (dx == 1u ? f.x : 1.0 - f.x) * (dy == 1u ? f.y : 1.0 - f.y);
      [[unroll]] for (uint g = 0u; g < QG; ++g)
        if (q0 + g < p.quads) acc[g] += w * quad_of(grad_out, e, q0 + g);
    }
  }
  [[unroll]] for (uint g = 0u; g < QG; ++g) {
    const uint q = q0 + g;
    if (q >= p.quads) continue;
    if (overflow) acc[g] = vec4(uintBitsToFloat(0x7fc00000u));
    [[unroll]] for (uint k = 0u; k < 4u; ++k) {
      const uint ch = 4u * q + k;
      if (ch >= p.channels) continue;
      const uint o = t * p.channels + ch;
      grad_image[o] = ACCUMULATE ? grad_image[o] + acc[g][k] : acc[g][k];
    }
  }
}
