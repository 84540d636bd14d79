#version 450
#extension GL_GOOGLE_include_directive : require
// grad_voxel[j, c..c+3] (+)= Σ_k Σ_{p in cell c_j - S·o_k, corner k of p == j} w[k, p] · grad_point[p]:
// the transpose of devoxelize as a gather in a fixed order (k, then the cell's positions x fastest).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform isamplerBuffer point_coords;   // rgba32i, (n_points, 4)
layout(binding = 1) uniform isamplerBuffer coarse_coords;  // rgba32i, (n_voxels, 4)
layout(std430, binding = 2) readonly buffer PointGrid { int point_grid[]; };
layout(std430, binding = 3) readonly buffer CornerRows { int corner_rows[]; };
layout(std430, binding = 4) readonly buffer CornerWeights { float corner_w[]; };
layout(std430, binding = 5) readonly buffer GradPoint { float grad_point[]; };  // (n_points, C)
layout(std430, binding = 6) buffer GradVoxel { float grad_voxel[]; };           // (n_voxels, C)
layout(push_constant) uniform Push {
  uint n_voxels, n_points, channels, groups;
  int point_stride, ratio;  // ratio = S / s
  int pnx, pny, pnz;
  uint accumulate;
} p;
#define channels p.channels
#include "features.glsl"
#include "find_point.glsl"
void main() {
  const uint i = global_index();
  if (i >= p.n_voxels * p.groups) return;
  const uint j = i / p.groups, c = 4 * (i - j * p.groups);
  const ivec4 cj = texelFetch(coarse_coords, int(j));
  const int r = p.ratio, cells = r * r * r, S = r * p.point_stride;
  const ivec3 dims = ivec3(p.pnx, p.pny, p.pnz);
  vec4 acc = vec4(0.0);
  for (uint k = 0; k < 8; ++k) {
    const ivec3 base = cj.xyz - S * ivec3(k & 1, (k >> 1) & 1, (k >> 2) & 1);
    for (int t = 0; t < cells; ++t) {
      const ivec3 u = ivec3(t % r, (t / r) % r, t / (r * r));
      const int q = find_point(ivec4(base + p.point_stride * u, cj.w), p.point_stride, dims);
      if (q >= 0 && corner_rows[k * p.n_points + uint(q)] == int(j))
        acc += corner_w[k * p.n_points + uint(q)] * LOAD4(grad_point, uint(q), c);
    }
  }
  STORE4(grad_voxel, j, c, acc, p.accumulate != 0);
}
