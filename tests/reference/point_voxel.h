// Double-precision reference of engine/ops/point_voxel, straight from the definitions: std::map lookups
// of the corners and cells, and backwards that scatter through the forward map (the GPU gathers), so the
// test also checks that the GPU's gathers are the forward map's transpose.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/ops/volume.h"
#include "tests/reference/volume.h"

namespace uniplane::ref {

struct RefPointVoxelMap {
  int64_t n_points = 0, n_voxels = 0;
  std::vector<int32_t> corner_rows;    // (8, n_points)
  std::vector<double> corner_weights;  // (8, n_points)
  std::vector<int32_t> cell_rows;      // (n_points)
  std::vector<int32_t> cell_counts;    // (n_voxels)
};

// Points outside the fragment's point-level grid get no corners and no cell; coarse voxels outside the
// coarse-level grid are never found (the engine's dense-lookup rule).
RefPointVoxelMap point_voxel_map(const ops::FragmentGrid& grid, const std::vector<Coord>& points,
                                 int point_stride, const std::vector<Coord>& coarse, int coarse_stride);

// Features are row-major (rows, channels).
std::vector<double> devoxelize(const RefPointVoxelMap& m, const std::vector<double>& voxel, int64_t channels);
std::vector<double> devoxelize_backward(const RefPointVoxelMap& m, const std::vector<double>& grad_points,
                                        int64_t channels);
std::vector<double> voxelize_mean(const RefPointVoxelMap& m, const std::vector<double>& points,
                                  int64_t channels);
std::vector<double> voxelize_mean_backward(const RefPointVoxelMap& m, const std::vector<double>& grad_voxels,
                                           int64_t channels);

}  // namespace uniplane::ref
