#include "host/gt/voxel_cloud.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "engine/util/error.h"

namespace uniplane::host {

namespace {

// 21 bits per axis, offset so cells from -2^20 to 2^20 - 1 fit.
uint64_t cell_key(const Eigen::Vector3i& c) {
  constexpr int64_t bias = int64_t(1) << 20;
  return (uint64_t(c.x() + bias) << 42) | (uint64_t(c.y() + bias) << 21) | uint64_t(c.z() + bias);
}

bool in_key_range(const Eigen::Vector3i& c) {
  constexpr int limit = 1 << 20;
  return (c.array() >= -limit).all() && (c.array() < limit).all();
}

}  // namespace

WorldVoxels::WorldVoxels(double voxel_size_m, const Eigen::Vector3d& grid_origin_m)
    : voxel_size_(voxel_size_m), origin_(grid_origin_m) {
  if (!(voxel_size_m > 0)) throw Error("world voxels: the voxel size must be > 0");
}

void WorldVoxels::add(const Eigen::Vector3d& position, const Eigen::Vector3d& viewpoint) {
  const Eigen::Vector3d g = (position - origin_) / voxel_size_;
  const Eigen::Vector3i c(int(std::lround(g.x())), int(std::lround(g.y())), int(std::lround(g.z())));
  if (!in_key_range(c)) throw Error("world voxels: a voxel lies more than 2^20 cells from the grid origin");
  const auto [it, inserted] = index_.try_emplace(cell_key(c), int(cells_.size()));
  if (inserted) {
    cells_.push_back(c);
    viewpoint_sum_.push_back(Eigen::Vector3d::Zero());
    seen_.push_back(0);
  }
  viewpoint_sum_[size_t(it->second)] += viewpoint;
  ++seen_[size_t(it->second)];
}

Eigen::Vector3d WorldVoxels::position(size_t i) const {
  return origin_ + cells_[i].cast<double>() * voxel_size_;
}

int WorldVoxels::index(const Eigen::Vector3i& cell) const {
  if (!in_key_range(cell)) return -1;
  const auto it = index_.find(cell_key(cell));
  return it == index_.end() ? -1 : it->second;
}

PointGraph voxel_point_graph(const WorldVoxels& voxels, const VoxelGraphOptions& o) {
  if (o.normal_radius < 1 || o.connect_radius < 1 || o.min_normal_cells < 3)
    throw Error("voxel point graph: radii must be >= 1 and a normal needs >= 3 cells");
  const size_t n = voxels.size();
  PointGraph g;
  g.points.resize(n);
  g.normals.assign(n, Eigen::Vector3d::Zero());
  g.offsets.assign(1, 0);
  const int r = std::max(o.normal_radius, o.connect_radius);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3i& c = voxels.cells()[i];
    g.points[i] = voxels.position(i);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    int count = 0;
    for (int dz = -r; dz <= r; ++dz)
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const int j = voxels.index(c + Eigen::Vector3i(dx, dy, dz));
          if (j < 0) continue;
          const int reach = std::max({std::abs(dx), std::abs(dy), std::abs(dz)});
          if (reach <= o.normal_radius) {
            const Eigen::Vector3d p = (c + Eigen::Vector3i(dx, dy, dz)).cast<double>();  // in cells
            sum += p, outer += p * p.transpose(), ++count;
          }
          if (reach <= o.connect_radius && size_t(j) != i) g.neighbours.push_back(j);
        }
    g.offsets.push_back(int(g.neighbours.size()));
    if (count < o.min_normal_cells) continue;
    const Eigen::Vector3d mean = sum / count;
    const Eigen::Matrix3d cov = outer / count - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    // Cells on one line span no plane: no normal.
    if (!(eig.eigenvalues()(1) > 1e-9)) continue;
    Eigen::Vector3d normal = eig.eigenvectors().col(0).normalized();
    if (normal.dot(voxels.viewpoint(i) - g.points[i]) < 0) normal = -normal;
    g.normals[i] = normal;
  }
  return g;
}

}  // namespace uniplane::host
