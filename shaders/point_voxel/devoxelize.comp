#version 450
#extension GL_GOOGLE_include_directive : require
// out[p, c..c+3] = Σ_k w[k, p] · voxel[rows[k, p], c..c+3]; one invocation per (point, 4 channels).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform isamplerBuffer corner_rows;  // r32i, (8, n_points)
layout(binding = 1) uniform samplerBuffer corner_w;      // r32f, (8, n_points)
layout(binding = 2) uniform samplerBuffer voxel;         // (n_voxels, C), r32f or rgba32f (kVec4)
layout(binding = 3, r32f) uniform writeonly imageBuffer out_f;  // (n_points, C)
layout(push_constant) uniform Push {
  uint n_points, channels, groups;
} p;
#define channels p.channels
#include "features.glsl"
void main() {
  const uint i = global_index();
  if (i >= p.n_points * p.groups) return;
  const uint pt = i / p.groups, c = 4 * (i - pt * p.groups);
  vec4 acc = vec4(0.0);
  for (uint k = 0; k < 8; ++k) {
    const int row = texelFetch(corner_rows, int(k * p.n_points + pt)).r;
    if (row >= 0) acc += texelFetch(corner_w, int(k * p.n_points + pt)).r * load4(voxel, uint(row), c);
  }
  IMAGE_WRITE4(out_f, pt, c, acc);
}
