// Occupancy ground truth for the coarse-to-fine volume (issue 6): the fragment's depth maps are
// TSDF-fused once per level, with the level's voxel size and a truncation of `truncation_voxels` voxels,
// and a voxel is occupied when |tsdf| < 1 and its weight > min_weight (seen by more than one view).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/ops/tsdf.h"

namespace uniplane::ops {

// One depth map: row-major (height, width) metres, 0 = no depth, and its camera.
struct DepthFrame {
  int width = 0;
  int height = 0;
  std::vector<float> depth;
  TsdfView view;
};

struct OccupancyOptions {
  std::array<double, 3> origin{0, 0, 0};  // world position of finest voxel (0, 0, 0)
  double finest_voxel_size = 0.04;        // metres
  std::array<int64_t, 3> finest_dims{96, 96, 96};
  std::vector<int> strides{1, 2, 4};  // level voxel size = finest · stride: 4 / 8 / 16 cm
  double truncation_voxels = 3;       // truncation = truncation_voxels · level voxel size
  float min_weight = 1;               // occupied needs weight > min_weight
  int64_t max_slab_voxels = 0;        // passed to TsdfOptions (tests)
  // Also mark a coarser voxel occupied when a finer level has an occupied voxel inside its cell
  // (floor(c / stride) · stride), so the levels nest and oracle pruning cannot drop an occupied finest
  // voxel for its ancestor's ground truth: a coarse level's target is then "this cell holds surface",
  // what pruning needs. Off: each level is its own TSDF's occupancy, as PlanarRecon. A coarse voxel
  // samples one point of its cell, which can lie outside the views (or across an occlusion edge) while
  // a finer voxel of the cell is seen: on the box-room test (tests/coarse_to_fine_test.cpp) this loses
  // 6% of the finest voxels with corner samples, 3% with centre samples.
  bool nest_finer_levels = true;
  // Sample a level's voxel at the centre of its cell of finest voxels, origin + (c + (stride − 1) / 2) ·
  // finest_voxel_size, instead of its corner (PlanarRecon's convention: false). Must match
  // CoarseToFineOptions::centre_samples (host/volume_net/coarse_to_fine.h).
  bool centre_samples = true;
};

struct OccupancyLevel {
  int stride = 1;
  double voxel_size = 0;
  std::array<int64_t, 3> dims{0, 0, 0};  // level voxels: ceil(finest_dims / stride)
  // Occupied voxels as finest-resolution indices (level index · stride), in increasing linear order of
  // the level grid (z, then y, then x): voxel c lies at origin + c · finest_voxel_size.
  std::vector<std::array<int32_t, 3>> coords;
};

// Fuses `frames` at every level (one TsdfVolume per level, submitted and waited on here). With
// nest_finer_levels the strides must each divide the next coarser one.
std::vector<OccupancyLevel> fuse_occupancy_levels(vk::Context& ctx, const std::vector<DepthFrame>& frames,
                                                  const OccupancyOptions& options = {});

// The occupied voxels of a fused volume (|tsdf| < 1 and weight > min_weight), as level indices in
// increasing linear order.
std::vector<std::array<int32_t, 3>> occupied_voxels(const TsdfHostVolume& volume, float min_weight);

}  // namespace uniplane::ops
