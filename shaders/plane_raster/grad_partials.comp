#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Backward, pass 2: one invocation per (block of BLOCK pixels of the chunk, plane) sums that plane's
// records of the block's pixels (found through slot_of; at most one per pixel), in pixel order, into partials
// (block_begin + block, plane, 10 + K + 3·T·R): slots 0..9 the record's geometry values, slot 10 + k the
// radius bin k (each record adds to its bins k0 and k0 + 1), slot 10 + K + 3·(t·R + j) + channel the texel
// (t, j) (each record spreads its colour gradient over its four bilinear corners).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint BLOCK = 1024;
layout(constant_id = 2) const uint BINS = 1;
layout(constant_id = 3) const uint TEXELS = 1;  // T·R
layout(std430, binding = 0) readonly buffer Records { float records[]; };  // (chunk, P, 20)
layout(std430, binding = 1) readonly buffer SlotOf { uint slot_of[]; };   // (chunk, P)
layout(std430, binding = 2) writeonly buffer Partials { float partials[]; };
layout(push_constant) uniform Push {
  uint views, height, width, planes, bins;
  uint pixel_begin, pixel_count;
  uint block_begin;
  float tau, near_t, parallel_eps;
  float bg_r, bg_g, bg_b;
  uint tex_t, tex_r;
  float soft;  // not read here: the block is the one every pass gets
} p;

float bin_sum[BINS];
float texel_sum[3u * TEXELS];

void add_texel(uint t, uint j, float weight, vec3 g) {
  const uint e = 3u * (t * p.tex_r + j);
  texel_sum[e] += weight * g.x;
  texel_sum[e + 1u] += weight * g.y;
  texel_sum[e + 2u] += weight * g.z;
}

void main() {
  const uint blocks = (p.pixel_count + BLOCK - 1u) / BLOCK;
  const uint e = global_index();
  if (e >= blocks * p.planes) return;
  const uint block = e / p.planes, plane = e - block * p.planes;
  float s[10];
  [[unroll]] for (uint c = 0u; c < 10u; ++c) s[c] = 0.0;
  for (uint k = 0u; k < BINS; ++k) bin_sum[k] = 0.0;
  for (uint k = 0u; k < 3u * TEXELS; ++k) texel_sum[k] = 0.0;
  const uint first = block * BLOCK, last = min(first + BLOCK, p.pixel_count);
  for (uint l = first; l < last; ++l) {
    const uint slot = slot_of[l * p.planes + plane];
    if (slot == 0xffffffffu) continue;
    const uint rec = (l * p.planes + slot) * 20u;
    [[unroll]] for (uint c = 0u; c < 10u; ++c) s[c] += records[rec + c];
    const uint k0 = floatBitsToUint(records[rec + 15u]);
    bin_sum[k0] += records[rec + 13u];
    bin_sum[(k0 + 1u) % BINS] += records[rec + 14u];
    const vec3 g = vec3(records[rec + 10u], records[rec + 11u], records[rec + 12u]);
    const uint corner = floatBitsToUint(records[rec + 16u]);
    const uint t0 = corner & 0xffffu, j0 = corner >> 16u;
    const uint t1 = (t0 + 1u) % p.tex_t, j1 = min(j0 + 1u, p.tex_r - 1u);
    const float wt = records[rec + 17u], wr = records[rec + 18u];
    add_texel(t0, j0, (1.0 - wt) * (1.0 - wr), g);
    add_texel(t1, j0, wt * (1.0 - wr), g);
    add_texel(t0, j1, (1.0 - wt) * wr, g);
    add_texel(t1, j1, wt * wr, g);
  }
  const uint out_base = ((p.block_begin + block) * p.planes + plane) * (10u + BINS + 3u * TEXELS);
  [[unroll]] for (uint c = 0u; c < 10u; ++c) partials[out_base + c] = s[c];
  for (uint k = 0u; k < BINS; ++k) partials[out_base + 10u + k] = bin_sum[k];
  for (uint k = 0u; k < 3u * TEXELS; ++k) partials[out_base + 10u + BINS + k] = texel_sum[k];
}
