#version 450
#extension GL_GOOGLE_include_directive : require
// Per coarse voxel j: its entry list (voxel_entries.glsl) at offsets[j]: the point rows and weights.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform isamplerBuffer coarse_coords;  // rgba32i, (n_voxels, 4)
layout(binding = 1) uniform isamplerBuffer point_grid;   // r32i, (nz, ny, nx)
layout(binding = 2) uniform isamplerBuffer corner_rows;  // r32i, (8, n_points)
layout(binding = 3) uniform samplerBuffer corner_w;      // r32f, (8, n_points)
layout(binding = 4) uniform usamplerBuffer offsets;      // r32ui, (n_voxels + 1)
layout(binding = 5, r32i) uniform writeonly iimageBuffer entry_points;
layout(binding = 6, r32f) uniform writeonly imageBuffer entry_w;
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
  int at = int(texelFetch(offsets, int(j)).r);
  FOR_VOXEL_ENTRIES(j, cj) {
    imageStore(entry_points, at, ivec4(q));
    imageStore(entry_w, at, vec4(w));
    ++at;
  }
  END_FOR_VOXEL_ENTRIES
}
