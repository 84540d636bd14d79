#version 450
#extension GL_GOOGLE_include_directive : require
// out[p, c..c+3] = Σ_k w[k, p] · voxel[rows[k, p], c..c+3]; one invocation per (point, 4 channels).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer CornerRows { int corner_rows[]; };
layout(std430, binding = 1) readonly buffer CornerWeights { float corner_w[]; };
layout(std430, binding = 2) readonly buffer Voxel { float voxel[]; };  // (n_voxels, C)
layout(std430, binding = 3) writeonly buffer Out { float out_f[]; };  // (n_points, C)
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
    const int row = corner_rows[k * p.n_points + pt];
    if (row >= 0) acc += corner_w[k * p.n_points + pt] * LOAD4(voxel, uint(row), c);
  }
  out_f[pt * channels + c] = acc.x;
  if (c + 1 < channels) out_f[pt * channels + c + 1] = acc.y;
  if (c + 2 < channels) out_f[pt * channels + c + 2] = acc.z;
  if (c + 3 < channels) out_f[pt * channels + c + 3] = acc.w;
}
