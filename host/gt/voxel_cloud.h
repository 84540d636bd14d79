// Occupied voxels of many fragments united on one world voxel grid (a cell seen by several fragments
// counts once), and the point cloud sequential RANSAC (sequential_ransac.h) runs on: one point per cell
// at the cell's position, a normal from the principal axes of the cells around it, oriented towards the
// cameras that saw it, and the grid neighbourhood as the graph its connected parts are taken in.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "host/gt/sequential_ransac.h"

namespace uniplane::host {

class WorldVoxels {
 public:
  // Cell c is the voxel at grid_origin + c · voxel_size (the fragment volumes are snapped to this grid).
  WorldVoxels(double voxel_size_m, const Eigen::Vector3d& grid_origin_m);

  // Adds the voxel at `position` (rounded to the nearest cell), seen from `viewpoint` (a camera centre).
  void add(const Eigen::Vector3d& position, const Eigen::Vector3d& viewpoint);

  size_t size() const { return cells_.size(); }
  double voxel_size() const { return voxel_size_; }
  const std::vector<Eigen::Vector3i>& cells() const { return cells_; }
  Eigen::Vector3d position(size_t i) const;
  // The mean of the viewpoints the cell was added with.
  Eigen::Vector3d viewpoint(size_t i) const { return viewpoint_sum_[i] / double(seen_[i]); }
  int index(const Eigen::Vector3i& cell) const;  // -1 when absent

 private:
  double voxel_size_;
  Eigen::Vector3d origin_;
  std::vector<Eigen::Vector3i> cells_;
  std::vector<Eigen::Vector3d> viewpoint_sum_;
  std::vector<int> seen_;
  std::unordered_map<uint64_t, int> index_;
};

struct VoxelGraphOptions {
  int normal_radius = 2;     // cells (Chebyshev) whose positions give a cell's normal: a 5x5x5 window
  int connect_radius = 2;    // cells joined in the graph (PlanarRecon connects through a kernel-5 max-pool)
  int min_normal_cells = 5;  // fewer cells in the window: no normal (the point cannot seed or join)
};

// Points at the cells' positions, unit normals (smallest principal axis of the window, pointing to the
// cell's viewpoint), the symmetric neighbour graph of the cells within connect_radius.
PointGraph voxel_point_graph(const WorldVoxels& voxels, const VoxelGraphOptions& options = {});

}  // namespace uniplane::host
