#include "host/training/target_assembly.h"

#include "engine/util/error.h"
#include "host/pipeline/pipeline.h"
#include "host/volume_net/coarse_to_fine.h"

namespace uniplane::host::training {

Eigen::Vector3d voxel_position(const ops::FragmentGrid& grid, const std::array<int32_t, 3>& c) {
  return {grid.origin[0] + c[0] * grid.voxel_size, grid.origin[1] + c[1] * grid.voxel_size,
          grid.origin[2] + c[2] * grid.voxel_size};
}

bool has_occupancy_stride(const std::vector<ops::OccupancyLevel>& occupancy, int stride) {
  for (const auto& l : occupancy)
    if (l.stride == stride) return true;
  return false;
}

std::vector<std::vector<float>> occupancy_targets(const ops::FragmentGrid& grid,
                                                  const std::vector<LevelVoxels>& levels,
                                                  const std::vector<ops::OccupancyLevel>& occupancy,
                                                  const std::string& op) {
  const volume_net::OracleOccupancy oracle(grid, occupancy);
  std::vector<std::vector<float>> out;
  for (const LevelVoxels& level : levels) {
    if (!has_occupancy_stride(occupancy, level.stride))
      throw Error(op + ": no occupancy ground truth at level stride " + std::to_string(level.stride));
    std::vector<float> occ(level.coords.size());
    for (size_t v = 0; v < occ.size(); ++v) {
      const auto& c = level.coords[v];
      occ[v] = oracle.occupied(level.stride, c[0], c[1], c[2]) ? 1.0f : 0.0f;
    }
    out.push_back(std::move(occ));
  }
  return out;
}

void assign_plane_targets(FragmentTargets& t, const ops::FragmentGrid& grid, const LevelVoxels& finest,
                          const std::vector<int>& source, const std::vector<TargetPlane>& planes,
                          int64_t min_plane_voxels, double offset_scale_m) {
  const size_t n = finest.coords.size();
  std::vector<int64_t> count(planes.size(), 0);
  for (int s : source)
    if (s >= 0) ++count[size_t(s)];
  std::vector<int> compact(planes.size(), -1);
  t.num_planes = 0;
  t.scene_plane.clear();
  for (size_t k = 0; k < planes.size(); ++k)
    if (count[k] >= min_plane_voxels) {
      compact[k] = t.num_planes++;
      t.scene_plane.push_back(planes[k].id);
    }
  t.plane.assign(n, -1);
  t.plane_centre.assign(size_t(t.num_planes), Eigen::Vector3d::Zero());
  std::vector<int64_t> members(size_t(t.num_planes), 0);
  std::vector<int> plane_index(size_t(t.num_planes), -1);  // compact id -> index into planes
  for (size_t v = 0; v < n; ++v) {
    if (source[v] < 0 || compact[size_t(source[v])] < 0) continue;
    t.plane[v] = compact[size_t(source[v])];
    plane_index[size_t(t.plane[v])] = source[v];
    t.plane_centre[size_t(t.plane[v])] += voxel_position(grid, finest.coords[v]);
    ++members[size_t(t.plane[v])];
  }
  for (int g = 0; g < t.num_planes; ++g) t.plane_centre[size_t(g)] /= double(members[size_t(g)]);

  t.normal.assign(3 * n, 0.0f);
  t.offset.assign(n, 0.0f);
  t.center.assign(3 * n, 0.0f);
  for (size_t v = 0; v < n; ++v) {
    if (t.plane[v] < 0) continue;
    const TargetPlane& p = planes[size_t(plane_index[size_t(t.plane[v])])];
    const Eigen::Vector3d x = voxel_position(grid, finest.coords[v]);
    const Eigen::Vector3d c = t.plane_centre[size_t(t.plane[v])] - x;
    t.offset[v] = float(-(p.normal.dot(x) + p.offset) / offset_scale_m);
    for (int a = 0; a < 3; ++a) {
      t.normal[3 * v + size_t(a)] = float(p.normal[a]);
      t.center[3 * v + size_t(a)] = float(c[a]);
    }
  }
}

std::vector<LevelVoxels> output_level_voxels(const pipeline::FragmentOutputs& out) {
  std::vector<LevelVoxels> levels;
  for (const auto& level : out.levels) {
    LevelVoxels l;
    l.stride = level.voxels.stride;
    if (level.voxels.size() > 0) {
      const auto c = level.voxels.coords.download<int32_t>();
      l.coords.resize(size_t(level.voxels.size()));
      for (size_t v = 0; v < l.coords.size(); ++v) l.coords[v] = {c[4 * v], c[4 * v + 1], c[4 * v + 2]};
    }
    levels.push_back(std::move(l));
  }
  return levels;
}

}  // namespace uniplane::host::training
