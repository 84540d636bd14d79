#version 450
#extension GL_GOOGLE_include_directive : require
// Per point: adds 1 to the entry count of each coarse voxel that lists it (voxel_entries.glsl: corner k
// present, weight non-zero or k = 0) and to its cell's point count. Integer atomics (zero-filled
// beforehand): the counts are the same in any order, so they are deterministic.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer CornerRows { int corner_rows[]; };     // (8, n_points)
layout(std430, binding = 1) readonly buffer CornerWeights { float corner_w[]; };  // (8, n_points)
layout(std430, binding = 2) buffer EntryCounts { uint entry_counts[]; };
layout(std430, binding = 3) buffer CellCounts { int cell_counts[]; };
layout(push_constant) uniform Push {
  uint n_points;
} p;
void main() {
  const uint i = global_index();
  if (i >= p.n_points) return;
  const int cell = corner_rows[i];
  if (cell >= 0) {
    atomicAdd(entry_counts[cell], 1u);
    atomicAdd(cell_counts[cell], 1);
  }
  for (uint k = 1u; k < 8u; ++k) {
    const int row = corner_rows[k * p.n_points + i];
    if (row >= 0 && corner_w[k * p.n_points + i] != 0.0) atomicAdd(entry_counts[row], 1u);
  }
}
