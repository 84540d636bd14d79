#version 450
#extension GL_GOOGLE_include_directive : require
// grad_point[p, c..c+3] (+)= grad_voxel[v, c..c+3] / count[v] for v = cell of p; 0 for dropped points.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer CellRows { int cell_rows[]; };
layout(std430, binding = 1) readonly buffer Counts { int counts[]; };
layout(std430, binding = 2) readonly buffer GradVoxel { float grad_voxel[]; };  // (n_voxels, C)
layout(std430, binding = 3) buffer GradPoint { float grad_point[]; };           // (n_points, C)
layout(push_constant) uniform Push {
  uint n_points, channels, groups, accumulate;
} p;
#define channels p.channels
#include "features.glsl"
void main() {
  const uint i = global_index();
  if (i >= p.n_points * p.groups) return;
  const uint pt = i / p.groups, c = 4 * (i - pt * p.groups);
  const int v = cell_rows[pt];
  // A point with a cell makes that cell's count >= 1.
  const vec4 g = v >= 0 ? LOAD4(grad_voxel, uint(v), c) / float(counts[v]) : vec4(0.0);
  STORE4(grad_point, pt, c, g, p.accumulate != 0);
}
