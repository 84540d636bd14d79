// SPVCNN's point branch (issue 6, point 3; research/planarrecon.md §3, torchsparse v1 semantics): features
// move between a level's voxels ("points", a SparseVoxels set at stride s) and a coarser set of the same
// U-Net at stride S (a multiple of s).
//
// voxel_to_point (trilinear devoxelisation): for point p, base = floor(p / S) · S per axis, f = (p - base)
// / S; corner k = ox + 2oy + 4oz sits at base + S · (ox, oy, oz) (the order of kernel_map.h's down map)
// with weight Π_axis (o ? f : 1 - f). Corners missing from the coarse set weigh 0, then the weights are
// renormalised, w /= (Σ w + 1e-8) (torchsparse calc_ti_weights). out[p] = Σ_k w_k · voxel[corner_k].
// point_to_voxel (voxelize mean): voxel v gets the mean of the points with floor(p / S) · S == v (0 when
// none); points whose cell is not in the coarse set are dropped.
//
// Both backwards are gathers in a fixed order, so they are deterministic (no float atomics): coarse voxel
// j collects, for k = 0..7, the points of the cell c_j - S · o_k (positions in x-fastest order, looked up
// in the points' dense index grid) whose corner k is j; point p reads its cell's gradient / count. The map
// lists each voxel's points once (integer-atomic counts, a fixed-order scan, then each voxel writes its
// list), so the per-channel passes only walk real entries.
//
// Lookups use the dense index grids of the fragment (engine/ops/volume.h), so both sets must lie inside
// the fragment grid: a point outside it (or one another batch's point shadows in the index grid) is
// dropped (no corners, no cell), a coarse voxel outside it is never found. The batch index must match.
#pragma once

#include <array>
#include <cstdint>

#include "engine/ops/grad_out.h"
#include "engine/ops/sparse_voxels.h"
#include "engine/ops/volume.h"
#include "engine/tensor.h"

namespace uniplane::ops {

struct PointVoxelMap {
  int point_stride = 1, coarse_stride = 1;
  int64_t n_points = 0, n_voxels = 0;
  Tensor corner_rows;     // (8, n_points) i32: coarse row of corner k of each point, or -1
  Tensor corner_weights;  // (8, n_points) f32: renormalised trilinear weights (0 for missing corners)
  Tensor cell_rows;       // (n_points) i32: coarse row of floor(p/S)*S, or -1
  Tensor cell_counts;     // (n_voxels) i32: points per coarse voxel
  // The transposed map for the gathers over a coarse voxel's points: voxel j's entries are
  // voxel_offsets[j] .. voxel_offsets[j + 1] of voxel_points / voxel_weights, in a fixed order (k = 0..7,
  // then the positions of the cell c_j - S · o_k, x fastest), entries of weight 0 left out except for k = 0;
  // its first cell_counts[j] entries are the points of its cell.
  Tensor voxel_offsets;  // (n_voxels + 1) u32
  Tensor voxel_points;   // (8 · n_points) i32: point rows (the first voxel_offsets[n_voxels] used)
  Tensor voxel_weights;  // (8 · n_points) f32: their corner weights
  // The inputs and the points' lookup, kept for callers (the passes above need only the lists).
  Tensor point_coords;                  // (n_points, 4) i32, the points' coordinates
  Tensor coarse_coords;                 // (n_voxels, 4) i32
  Tensor point_grid;                    // the points' dense index grid (volume.h index_grid)
  std::array<int32_t, 3> point_dims{};  // its (nx, ny, nz)
};

// Records into rec. Both sets sorted/unique (engine/ops/sparse_voxels.h); coarse.stride a multiple of
// points.stride. Refuses ratios S / s whose probe passes exceed the device's loop limit (8 (S/s)³
// iterations per voxel).
PointVoxelMap point_voxel_map(vk::Recorder& rec, const FragmentGrid& grid, const SparseVoxels& points,
                              const SparseVoxels& coarse);

// (n_points, C) trilinear interpolation of voxel_features (n_voxels, C).
Tensor devoxelize(vk::Recorder& rec, const PointVoxelMap& map, const Tensor& voxel_features);
// (n_voxels, C) gradient of the voxel features from the points' gradient (n_points, C).
Tensor devoxelize_backward(vk::Recorder& rec, const PointVoxelMap& map, const Tensor& grad_points);
// The same, written into (or accumulated onto) grad_voxels.
void devoxelize_backward(vk::Recorder& rec, const PointVoxelMap& map, const Tensor& grad_points,
                         const GradOut& grad_voxels);

// (n_voxels, C) mean of the points' features (n_points, C) per coarse cell.
Tensor voxelize_mean(vk::Recorder& rec, const PointVoxelMap& map, const Tensor& point_features);
// (n_points, C): grad_voxels[v(p)] / count[v(p)], 0 for dropped points.
Tensor voxelize_mean_backward(vk::Recorder& rec, const PointVoxelMap& map, const Tensor& grad_voxels);
void voxelize_mean_backward(vk::Recorder& rec, const PointVoxelMap& map, const Tensor& grad_voxels,
                            const GradOut& grad_points);

}  // namespace uniplane::ops
