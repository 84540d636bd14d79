// grad_point[p, :] (+)= grad_voxel[v, :] / count[v] for v = cell of p; 0 for dropped points. One
// invocation per point, every 4 channels.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform isamplerBuffer cell_rows;   // r32i, (n_points)
layout(binding = 1) uniform isamplerBuffer counts;      // r32i, (n_voxels)
layout(binding = 2) uniform samplerBuffer grad_voxel;   // (n_voxels, C), r32f or rgba32f (kVec4)
layout(binding = 3, OUT_FORMAT) uniform imageBuffer grad_point;  // (n_points, C)
layout(push_constant) uniform Push {
  uint n_points, channels, accumulate;
} p;
#define channels p.channels
#include "features.glsl"
void main() {
  const uint pt = global_index();
  if (pt >= p.n_points) return;
  const int v = texelFetch(cell_rows, int(pt)).r;
  // A point with a cell makes that cell's count >= 1; a dropped point gets exact zeros.
  const float count = v >= 0 ? float(texelFetch(counts, v).r) : 1.0;
  const uint row = uint(max(v, 0));
  for (uint c = 0; c < channels; c += 4) {
    const vec4 g = v >= 0 ? load4(grad_voxel, row, c) / count : vec4(0.0);
    STORE_OUT(grad_point, pt, c, g, p.accumulate != 0);
  }
}
