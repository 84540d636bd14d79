// grad_voxel[j, c..c+3] (+)= Σ over voxel j's entries (point q, weight w) of w · grad_point[q]: the
// transpose of devoxelize as a gather over the fixed-order lists point_voxel_map built (voxel_entries.glsl).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform usamplerBuffer offsets;       // r32ui, (n_voxels + 1)
layout(binding = 1) uniform isamplerBuffer entry_points;  // r32i
layout(binding = 2) uniform samplerBuffer entry_w;        // r32f
layout(binding = 3) uniform samplerBuffer grad_point;     // (n_points, C), r32f or rgba32f (kVec4)
layout(binding = 4, OUT_FORMAT) uniform imageBuffer grad_voxel;  // (n_voxels, C)
layout(push_constant) uniform Push {
  uint n_voxels, channels, groups, accumulate;
} p;
#define channels p.channels
#include "features.glsl"
void main() {
  const uint i = global_index();
  if (i >= p.n_voxels * p.groups) return;
  const uint j = i / p.groups, c = 4 * (i - j * p.groups);
  vec4 acc = vec4(0.0);
  const int end = int(texelFetch(offsets, int(j + 1)).r);
  for (int e = int(texelFetch(offsets, int(j)).r); e < end; ++e)
    acc += texelFetch(entry_w, e).r * load4(grad_point, uint(texelFetch(entry_points, e).r), c);
  STORE_OUT(grad_voxel, j, c, acc, p.accumulate != 0);
}
