#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Backward, pass 2: one invocation per (block of BLOCK pixels of the chunk, plane) sums that plane's
// records of the block's pixels (found through slot_of; at most one per pixel), in pixel order, into partials
// (block_begin + block, plane, 13 + K): slots 0..12 the record's first 13 values, slot 13 + k the radius
// bin k (each record adds to its bins k0 and k0 + 1).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint BLOCK = 1024;
layout(constant_id = 2) const uint BINS = 1;
layout(std430, binding = 0) readonly buffer Records { float records[]; };  // (chunk, P, 16)
layout(std430, binding = 1) readonly buffer SlotOf { uint slot_of[]; };   // (chunk, P)
layout(std430, binding = 2) writeonly buffer Partials { float partials[]; };
layout(push_constant) uniform Push {
  uint views, height, width, planes, bins;
  uint pixel_begin, pixel_count;
  uint block_begin;
  float tau, near_t, parallel_eps;
  float bg_r, bg_g, bg_b;
} p;

float bin_sum[BINS];

void main() {
  const uint blocks = (p.pixel_count + BLOCK - 1u) / BLOCK;
  const uint e = global_index();
  if (e >= blocks * p.planes) return;
  const uint block = e / p.planes, plane = e - block * p.planes;
  float s[13];
  [[unroll]] for (uint c = 0u; c < 13u; ++c) s[c] = 0.0;
  for (uint k = 0u; k < BINS; ++k) bin_sum[k] = 0.0;
  const uint first = block * BLOCK, last = min(first + BLOCK, p.pixel_count);
  for (uint l = first; l < last; ++l) {
    const uint slot = slot_of[l * p.planes + plane];
    if (slot == 0xffffffffu) continue;
    const uint rec = (l * p.planes + slot) * 16u;
    [[unroll]] for (uint c = 0u; c < 13u; ++c) s[c] += records[rec + c];
    const uint k0 = floatBitsToUint(records[rec + 15u]);
    bin_sum[k0] += records[rec + 13u];
    bin_sum[(k0 + 1u) % BINS] += records[rec + 14u];
  }
  const uint out_base = ((p.block_begin + block) * p.planes + plane) * (13u + BINS);
  [[unroll]] for (uint c = 0u; c < 13u; ++c) partials[out_base + c] = s[c];
  for (uint k = 0u; k < BINS; ++k) partials[out_base + 13u + k] = bin_sum[k];
}
