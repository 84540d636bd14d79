#version 450
#extension GL_GOOGLE_include_directive : require
// Backward, pass 3: one invocation per (plane, slot) sums the partials of every block in block order and
// writes (or, per ACCUMULATE bit, adds to) the gradient of its parameter: slots 0-2 normal, 3 offset,
// 4-6 centre, 7-9 axis, 10 + k radius bin k, 10 + K + c the colour texture's value c (texel-major, RGB). Bit b of WANT / ACCUMULATE: normals (0),
// offsets (1), centres (2), axes (3), colours (4), radii (5).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint WANT = 0;
layout(constant_id = 2) const uint ACCUMULATE = 0;
layout(std430, binding = 0) readonly buffer Partials { float partials[]; };  // (blocks, P, 10 + K + 3TR)
layout(std430, binding = 1) buffer DNormals { float dnormals[]; };
layout(std430, binding = 2) buffer DOffsets { float doffsets[]; };
layout(std430, binding = 3) buffer DCentres { float dcentres[]; };
layout(std430, binding = 4) buffer DAxes { float daxes[]; };
layout(std430, binding = 5) buffer DColours { float dcolours[]; };
layout(std430, binding = 6) buffer DRadii { float dradii[]; };
layout(push_constant) uniform Push {
  uint planes, bins, blocks, colour_values;  // colour_values = 3·T·R
} p;

void main() {
  const uint slots = 10u + p.bins + p.colour_values;
  const uint e = global_index();
  if (e >= p.planes * slots) return;
  const uint plane = e / slots, slot = e - plane * slots;
  const uint kind =
      slot < 3u ? 0u : slot == 3u ? 1u : slot < 7u ? 2u : slot < 10u ? 3u : slot < 10u + p.bins ? 5u : 4u;
  if ((WANT & (1u << kind)) == 0u) return;
  float s = 0.0;
  for (uint b = 0u; b < p.blocks; ++b) s += partials[(b * p.planes + plane) * slots + slot];
  const bool acc = (ACCUMULATE & (1u << kind)) != 0u;
  if (kind == 0u) {
    const uint j = 3u * plane + slot;
    dnormals[j] = acc ? dnormals[j] + s : s;
  } else if (kind == 1u) {
    doffsets[plane] = acc ? doffsets[plane] + s : s;
  } else if (kind == 2u) {
    const uint j = 3u * plane + slot - 4u;
    dcentres[j] = acc ? dcentres[j] + s : s;
  } else if (kind == 3u) {
    const uint j = 3u * plane + slot - 7u;
    daxes[j] = acc ? daxes[j] + s : s;
  } else if (kind == 4u) {
    const uint j = plane * p.colour_values + slot - 10u - p.bins;
    dcolours[j] = acc ? dcolours[j] + s : s;
  } else {
    const uint j = plane * p.bins + slot - 10u;
    dradii[j] = acc ? dradii[j] + s : s;
  }
}
