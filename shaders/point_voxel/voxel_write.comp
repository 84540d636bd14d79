#version 450
#extension GL_GOOGLE_include_directive : require
// Per coarse voxel j: its entry list (voxel_entries.glsl) at offsets[j]: the point rows and weights.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform isamplerBuffer coarse_coords;  // rgba32i, (n_voxels, 4)
layout(std430, binding = 1) readonly buffer PointGrid { int point_grid[]; };
layout(std430, binding = 2) readonly buffer CornerRows { int corner_rows[]; };
layout(std430, binding = 3) readonly buffer CornerWeights { float corner_w[]; };
layout(std430, binding = 4) readonly buffer Offsets { uint offsets[]; };  // (n_voxels + 1)
layout(std430, binding = 5) writeonly buffer EntryPoints { int entry_points[]; };
layout(std430, binding = 6) writeonly buffer EntryWeights { float entry_w[]; };
layout(push_constant) uniform Push {
  uint n_voxels, n_points;
  int point_stride, ratio;
  int pnx, pny, pnz;
} p;
#include "voxel_entries.glsl"
void main() {
  const uint j = global_index();
  if (j >= p.n_voxels) return;
  const ivec3 cj = texelFetch(coarse_coords, int(j)).xyz;
  uint at = offsets[j];
  FOR_VOXEL_ENTRIES(j, cj) {
    entry_points[at] = q;
    entry_w[at] = w;
    ++at;
  }
  END_FOR_VOXEL_ENTRIES
}
