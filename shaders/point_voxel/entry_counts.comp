#version 450
#extension GL_GOOGLE_include_directive : require
// Per point: adds 1 to the entry count of each coarse voxel that lists it (voxel_entries.glsl: corner k
// present, weight non-zero or k = 0) and to its cell's point count. Integer atomics (zero-filled
// beforehand): the counts are the same in any order, so they are deterministic.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform isamplerBuffer corner_rows;  // r32i, (8, n_points)
layout(binding = 1) uniform samplerBuffer corner_w;      // r32f, (8, n_points)
layout(std430, binding = 2) buffer EntryCounts { uint entry_counts[]; };
layout(std430, binding = 3) buffer CellCounts { int cell_counts[]; };
layout(push_constant) uniform Push {
  uint n_points;
} p;
void main() {
  const uint i = global_index();
  if (i >= p.n_points) return;
  const int cell = texelFetch(corner_rows, int(i)).r;
  if (cell >= 0) {
    atomicAdd(entry_counts[cell], 1u);
    atomicAdd(cell_counts[cell], 1);
  }
  for (uint k = 1u; k < 8u; ++k) {
    const int e = int(k * p.n_points + i);
    if (texelFetch(corner_rows, e).r >= 0 && texelFetch(corner_w, e).r != 0.0)
      atomicAdd(entry_counts[texelFetch(corner_rows, e).r], 1u);
  }
}
