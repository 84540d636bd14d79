// out[p, :] = Σ_k w[k, p] · voxel[rows[k, p], :]; one invocation per point: its 8 corners are fetched
// once, then every 4 channels (fewer, fatter invocations: the per-invocation cost dominates on CPU devices).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform isamplerBuffer corner_rows;  // r32i, (8, n_points)
layout(binding = 1) uniform samplerBuffer corner_w;      // r32f, (8, n_points)
layout(binding = 2) uniform samplerBuffer voxel;         // (n_voxels, C), r32f or rgba32f (kVec4)
layout(binding = 3, OUT_FORMAT) uniform imageBuffer out_f;  // (n_points, C)
layout(push_constant) uniform Push {
  uint n_points, channels;
} p;
#define channels p.channels
#include "features.glsl"
void main() {
  const uint pt = global_index();
  if (pt >= p.n_points) return;
  const uint n = p.n_points;
  // A missing corner reads row 0 (any valid row) and contributes exactly 0 by a select, so non-finite
  // features of other voxels never leak in.
#define CORNER(k)                                                \
  const int r##k = texelFetch(corner_rows, int(k * n + pt)).r;   \
  const float w##k = texelFetch(corner_w, int(k * n + pt)).r;    \
  const uint q##k = uint(max(r##k, 0));
#define TERM(k) (r##k >= 0 ? w##k * load4(voxel, q##k, c) : vec4(0.0))
  CORNER(0) CORNER(1) CORNER(2) CORNER(3) CORNER(4) CORNER(5) CORNER(6) CORNER(7)
  for (uint c = 0; c < channels; c += 4) {
    const vec4 acc = TERM(0) + TERM(1) + TERM(2) + TERM(3) + TERM(4) + TERM(5) + TERM(6) + TERM(7);
    STORE_OUT(out_f, pt, c, acc, false);
  }
}
