#version 450
#extension GL_GOOGLE_include_directive : require
// Per coarse voxel j: the number of points whose cell is j, over the (S/s)³ positions of the cell.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform isamplerBuffer point_coords;   // rgba32i, (n_points, 4)
layout(binding = 1) uniform isamplerBuffer coarse_coords;  // rgba32i, (n_voxels, 4)
layout(std430, binding = 2) readonly buffer PointGrid { int point_grid[]; };
layout(std430, binding = 3) readonly buffer CellRows { int cell_rows[]; };
layout(std430, binding = 4) writeonly buffer Counts { int counts[]; };
layout(push_constant) uniform Push {
  uint n_voxels;
  int point_stride, ratio;  // ratio = S / s
  int pnx, pny, pnz;
} p;
#include "find_point.glsl"
void main() {
  const uint j = global_index();
  if (j >= p.n_voxels) return;
  const ivec4 c = texelFetch(coarse_coords, int(j));
  const int r = p.ratio, cells = r * r * r;
  int count = 0;
  for (int t = 0; t < cells; ++t) {
    const ivec3 u = ivec3(t % r, (t / r) % r, t / (r * r));
    const int q = find_point(ivec4(c.xyz + p.point_stride * u, c.w), p.point_stride, ivec3(p.pnx, p.pny, p.pnz));
    if (q >= 0 && cell_rows[q] == int(j)) ++count;
  }
  counts[j] = count;
}
