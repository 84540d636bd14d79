#version 450
#extension GL_GOOGLE_include_directive : require
// grad_point[p, c..c+3] (+)= grad_voxel[v, c..c+3] / count[v] for v = cell of p; 0 for dropped points.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform isamplerBuffer cell_rows;   // r32i, (n_points)
layout(binding = 1) uniform isamplerBuffer counts;      // r32i, (n_voxels)
layout(binding = 2) uniform samplerBuffer grad_voxel;   // (n_voxels, C), r32f or rgba32f (kVec4)
layout(binding = 3, r32f) uniform imageBuffer grad_point;  // (n_points, C)
layout(push_constant) uniform Push {
  uint n_points, channels, groups, accumulate;
} p;
#define channels p.channels
#include "features.glsl"
void main() {
  const uint i = global_index();
  if (i >= p.n_points * p.groups) return;
  const uint pt = i / p.groups, c = 4 * (i - pt * p.groups);
  const int v = texelFetch(cell_rows, int(pt)).r;
  // A point with a cell makes that cell's count >= 1.
  const vec4 g = v >= 0 ? load4(grad_voxel, uint(v), c) / float(texelFetch(counts, v).r) : vec4(0.0);
  IMAGE_STORE4(grad_point, pt, c, g, p.accumulate != 0);
}
