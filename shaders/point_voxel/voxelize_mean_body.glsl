// voxel[j, c..c+3] = mean of the points of cell j, 0 for none: the first counts[j] entries of voxel j's
// list (voxel_entries.glsl; a fixed order).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform usamplerBuffer offsets;       // r32ui, (n_voxels + 1)
layout(binding = 1) uniform isamplerBuffer entry_points;  // r32i
layout(binding = 2) uniform isamplerBuffer counts;        // r32i, (n_voxels)
layout(binding = 3) uniform samplerBuffer point_f;        // (n_points, C), r32f or rgba32f (kVec4)
layout(binding = 4, OUT_FORMAT) uniform imageBuffer voxel;  // (n_voxels, C)
layout(push_constant) uniform Push {
  uint n_voxels, channels, groups;
} p;
#define channels p.channels
#include "features.glsl"
void main() {
  const uint i = global_index();
  if (i >= p.n_voxels * p.groups) return;
  const uint j = i / p.groups, c = 4 * (i - j * p.groups);
  const int n = texelFetch(counts, int(j)).r;
  const int begin = int(texelFetch(offsets, int(j)).r), end = begin + n;
  vec4 acc = vec4(0.0);
  for (int e = begin; e < end; ++e) acc += load4(point_f, uint(texelFetch(entry_points, e).r), c);
  if (n > 0) acc /= float(n);
  STORE_OUT(voxel, j, c, acc, false);
}
