#version 450
#extension GL_GOOGLE_include_directive : require
// voxel[j, c..c+3] = mean of the points whose cell is j (positions x fastest, a fixed order), 0 for none.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform isamplerBuffer point_coords;   // rgba32i, (n_points, 4)
layout(binding = 1) uniform isamplerBuffer coarse_coords;  // rgba32i, (n_voxels, 4)
layout(std430, binding = 2) readonly buffer PointGrid { int point_grid[]; };
layout(std430, binding = 3) readonly buffer CellRows { int cell_rows[]; };
layout(std430, binding = 4) readonly buffer Counts { int counts[]; };
layout(std430, binding = 5) readonly buffer Points { float point_f[]; };  // (n_points, C)
layout(std430, binding = 6) writeonly buffer Voxel { float voxel[]; };   // (n_voxels, C)
layout(push_constant) uniform Push {
  uint n_voxels, channels, groups;
  int point_stride, ratio;
  int pnx, pny, pnz;
} p;
#define channels p.channels
#include "features.glsl"
#include "find_point.glsl"
void main() {
  const uint i = global_index();
  if (i >= p.n_voxels * p.groups) return;
  const uint j = i / p.groups, c = 4 * (i - j * p.groups);
  const ivec4 cj = texelFetch(coarse_coords, int(j));
  const int r = p.ratio, cells = r * r * r;
  const ivec3 dims = ivec3(p.pnx, p.pny, p.pnz);
  vec4 acc = vec4(0.0);
  for (int t = 0; t < cells; ++t) {
    const ivec3 u = ivec3(t % r, (t / r) % r, t / (r * r));
    const int q = find_point(ivec4(cj.xyz + p.point_stride * u, cj.w), p.point_stride, dims);
    if (q >= 0 && cell_rows[q] == int(j)) acc += LOAD4(point_f, uint(q), c);
  }
  const int n = counts[j];
  if (n > 0) acc /= float(n);
  voxel[j * channels + c] = acc.x;
  if (c + 1 < channels) voxel[j * channels + c + 1] = acc.y;
  if (c + 2 < channels) voxel[j * channels + c + 2] = acc.z;
  if (c + 3 < channels) voxel[j * channels + c + 3] = acc.w;
}
