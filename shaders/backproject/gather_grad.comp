#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Backward, pass 6 of 6: one invocation per (texel of a view, group of QG quads of 4 channels, sharing
// the entry lookups) gathers the gradient from every sample whose bilinear footprint covers the texel: the cells (y - dy, x - dx), dy, dx in
// {0, 1}, in that fixed order, each in ascending entry order. For voxel n with k valid views, sample s
// of view v and outputs m = mean, sd = std:
//   dL/ds = (dL/dm + dL/dsd · (s - m) / sd) / k,
// since dm/ds = 1/k and dsd/ds = (s - m) / (k · sd) (zero where the clamp max(var, 0) is active, which
// only happens when every s equals m, where (s - m) is 0 too). The sample is recomputed, not stored; the
// per-voxel factors come from grad_coefficients.comp as dL/ds = c1 + c2 · (s - m).
// A cell holding more than MAX_CELL entries (the most cell_binning/sort orders within the device's loop limit,
// ops::max_samples_per_cell) makes its texels' gradients NaN: loud, never a silently truncated sum.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool FEATURES_VEC4 = false;
layout(constant_id = 2) const uint QG = 1;  // quads per invocation
layout(constant_id = 3) const uint MAX_CELL = 0xffffffffu;
layout(binding = 0) uniform samplerBuffer features;
layout(binding = 1) uniform usamplerBuffer offsets;    // r32ui, cells + 1
layout(binding = 2) uniform usamplerBuffer list;       // r32ui, entries sorted per cell
layout(binding = 3) uniform samplerBuffer entry_frac;  // r32f, 2 per entry (fx, fy)
layout(binding = 4) uniform samplerBuffer coef;        // rgba32f, (N, quads, 2): c1, c2
layout(binding = 5) uniform samplerBuffer mean;        // (N, C): r32f, or rgba32f when FEATURES_VEC4
layout(std430, binding = 6) writeonly buffer GradFeatures { float grad_features[]; };
layout(push_constant) uniform Push {
  uint texels;  // V · H · W
  uint views, height, width, channels, quads;
  uint groups;  // ceil(quads / QG)
} p;
#include "sample.glsl"

// Channels 4q .. 4q+3 of the forward mean of voxel n (padded channels 0).
vec4 voxel_mean(const uint n, const uint q) {
  if (FEATURES_VEC4) return texelFetch(mean, int(n * p.quads + q));
  vec4 m = vec4(0.0);
  [[unroll]] for (uint c = 0u; c < 4u; ++c)
    if (4u * q + c < p.channels) m[c] = texelFetch(mean, int(n * p.channels + 4u * q + c)).r;
  return m;
}

void main() {
  const uint i = global_index();
  if (i >= p.texels * p.groups) return;
  const uint t = i / p.groups, q0 = (i - t * p.groups) * QG;
  const uint x = t % p.width, vy = t / p.width;
  const uint y = vy % p.height, v = vy / p.height;
  vec4 acc[QG];
  [[unroll]] for (uint g = 0u; g < QG; ++g) acc[g] = vec4(0.0);
  bool overflow = false;
  for (uint d = 0u; d < 4u; ++d) {
    const uint dx = d & 1u, dy = d >> 1;
    if (x < dx || y < dy) continue;
    const uint cell = t - dy * p.width - dx;
    const uint begin = texelFetch(offsets, int(cell)).r, end = texelFetch(offsets, int(cell + 1u)).r;
    if (end - begin > MAX_CELL) {
      overflow = true;
      continue;
    }
    for (uint k = begin; k < end; ++k) {
      const uint e = texelFetch(list, int(k)).r;
      const vec2 frac =
          vec2(texelFetch(entry_frac, int(2u * e)).r, texelFetch(entry_frac, int(2u * e + 1u)).r);
      const float w = (dx == 1u ? frac.x : 1.0 - frac.x) * (dy == 1u ? frac.y : 1.0 - frac.y);
      if (w == 0.0) continue;
      const uint n = e / p.views;
      const ivec2 corner = ivec2(int(x - dx), int(y - dy));
      [[unroll]] for (uint g = 0u; g < QG; ++g) {
        const uint q = q0 + g;
        if (q >= p.quads) continue;
        const vec4 s = sample_quad(v, corner, frac, q);
        const uint ci = 2u * (n * p.quads + q);
        acc[g] += w * (texelFetch(coef, int(ci)) + texelFetch(coef, int(ci + 1u)) * (s - voxel_mean(n, q)));
      }
    }
  }
  [[unroll]] for (uint g = 0u; g < QG; ++g) {
    const uint q = q0 + g;
    if (q >= p.quads) continue;
    if (overflow) acc[g] = vec4(uintBitsToFloat(0x7fc00000u));
    [[unroll]] for (uint c = 0u; c < 4u; ++c) {
      const uint ch = 4u * q + c;
      if (ch >= p.channels) continue;
      grad_features[t * p.channels + ch] = acc[g][c];
    }
  }
}
