#include "host/training/fragment_targets.h"

#include <cmath>
#include <limits>
#include <string>

#include "engine/nn/coarse_to_fine.h"
#include "engine/vk/error.h"
#include "host/pipeline/pipeline.h"

namespace uniplane::host::training {

namespace {

constexpr const char* kOp = "fragment_targets";

// p inside the convex counter-clockwise piece, or at most `margin` outside each of its edge lines.
bool inside_piece(const std::vector<Eigen::Vector2d>& piece, const Eigen::Vector2d& p, double margin) {
  for (size_t i = 0; i < piece.size(); ++i) {
    const Eigen::Vector2d& a = piece[i];
    const Eigen::Vector2d e = piece[(i + 1) % piece.size()] - a;
    const double len = e.norm();
    if (len == 0) continue;
    const Eigen::Vector2d r = p - a;
    if ((e.x() * r.y() - e.y() * r.x()) / len < -margin) return false;  // right of the edge: outside
  }
  return true;
}

// The scene plane voxel x lies on (module comment), or −1.
int plane_of(const synth::SynthScene& scene, const Eigen::Vector3d& x, double max_distance, double margin) {
  int best = -1;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const synth::SynthPlane& p : scene.planes) {
    const double distance = std::abs(p.normal.dot(x) + p.offset);
    if (distance > max_distance || distance >= best_distance) continue;
    const Eigen::Vector3d r = x - p.origin;
    const Eigen::Vector2d ab(r.dot(p.u_axis), r.dot(p.v_axis));
    for (const auto& piece : p.pieces)
      if (inside_piece(piece, ab, margin)) {
        best = p.id;
        best_distance = distance;
        break;
      }
  }
  return best;
}

Eigen::Vector3d position(const ops::FragmentGrid& grid, const std::array<int32_t, 3>& c) {
  return {grid.origin[0] + c[0] * grid.voxel_size, grid.origin[1] + c[1] * grid.voxel_size,
          grid.origin[2] + c[2] * grid.voxel_size};
}

LevelVoxels download_level(const ops::VoxelLevel& level) {
  LevelVoxels out;
  out.stride = level.stride;
  if (level.size() == 0) return out;
  const auto c = level.coords.download<int32_t>();
  out.coords.resize(size_t(level.size()));
  for (size_t v = 0; v < out.coords.size(); ++v) out.coords[v] = {c[4 * v], c[4 * v + 1], c[4 * v + 2]};
  return out;
}

}  // namespace

FragmentTargets fragment_targets(const synth::SynthScene& scene, const ops::FragmentGrid& grid,
                                 const LevelVoxels& finest, const std::vector<LevelVoxels>& levels,
                                 const std::vector<ops::OccupancyLevel>& occupancy,
                                 const FragmentTargetOptions& o) {
  if (!(o.max_distance_voxels > 0) || !(o.polygon_margin_voxels >= 0) || o.min_plane_voxels < 1 ||
      !(o.offset_scale_m > 0))
    throw Error(std::string(kOp) +
                ": options need max_distance_voxels > 0, polygon_margin_voxels >= 0, min_plane_voxels >= 1 "
                "and offset_scale_m > 0");
  if (finest.stride != 1)
    throw Error(std::string(kOp) + ": the finest level must have stride 1, got " +
                std::to_string(finest.stride));
  for (size_t i = 0; i < scene.planes.size(); ++i)
    if (scene.planes[i].id != int(i))
      throw Error(std::string(kOp) + ": scene plane ids must be their indices");
  const nn::OracleOccupancy oracle(grid, occupancy);
  const auto has_stride = [&](int stride) {
    for (const auto& l : occupancy)
      if (l.stride == stride) return true;
    return false;
  };
  if (o.require_occupied && !has_stride(1))
    throw Error(std::string(kOp) + ": require_occupied needs occupancy ground truth at stride 1");

  FragmentTargets t;
  for (const LevelVoxels& level : levels) {
    if (!has_stride(level.stride))
      throw Error(std::string(kOp) + ": no occupancy ground truth at level stride " +
                  std::to_string(level.stride));
    std::vector<float> occ(level.coords.size());
    for (size_t v = 0; v < occ.size(); ++v) {
      const auto& c = level.coords[v];
      occ[v] = oracle.occupied(level.stride, c[0], c[1], c[2]) ? 1.0f : 0.0f;
    }
    t.occupancy.push_back(std::move(occ));
  }

  // Scene plane of every finest voxel, then the compact numbering of planes with enough voxels.
  const size_t n = finest.coords.size();
  const double max_distance = o.max_distance_voxels * grid.voxel_size;
  const double margin = o.polygon_margin_voxels * grid.voxel_size;
  std::vector<int> scene_of(n, -1);
  std::vector<int64_t> count(scene.planes.size(), 0);
  for (size_t v = 0; v < n; ++v) {
    const auto& c = finest.coords[v];
    if (o.require_occupied && !oracle.occupied(1, c[0], c[1], c[2])) continue;
    scene_of[v] = plane_of(scene, position(grid, c), max_distance, margin);
    if (scene_of[v] >= 0) ++count[size_t(scene_of[v])];
  }
  std::vector<int> compact(scene.planes.size(), -1);
  for (size_t k = 0; k < scene.planes.size(); ++k)
    if (count[k] >= o.min_plane_voxels) {
      compact[k] = t.num_planes++;
      t.scene_plane.push_back(int(k));
    }
  t.plane.assign(n, -1);
  t.plane_centre.assign(size_t(t.num_planes), Eigen::Vector3d::Zero());
  std::vector<int64_t> members(size_t(t.num_planes), 0);
  for (size_t v = 0; v < n; ++v) {
    if (scene_of[v] < 0 || compact[size_t(scene_of[v])] < 0) continue;
    t.plane[v] = compact[size_t(scene_of[v])];
    t.plane_centre[size_t(t.plane[v])] += position(grid, finest.coords[v]);
    ++members[size_t(t.plane[v])];
  }
  for (int g = 0; g < t.num_planes; ++g) t.plane_centre[size_t(g)] /= double(members[size_t(g)]);

  t.normal.assign(3 * n, 0.0f);
  t.offset.assign(n, 0.0f);
  t.center.assign(3 * n, 0.0f);
  for (size_t v = 0; v < n; ++v) {
    if (t.plane[v] < 0) continue;
    const synth::SynthPlane& p = scene.planes[size_t(t.scene_plane[size_t(t.plane[v])])];
    const Eigen::Vector3d x = position(grid, finest.coords[v]);
    const Eigen::Vector3d c = t.plane_centre[size_t(t.plane[v])] - x;
    t.offset[v] = float(-(p.normal.dot(x) + p.offset) / o.offset_scale_m);
    for (int a = 0; a < 3; ++a) {
      t.normal[3 * v + size_t(a)] = float(p.normal[a]);
      t.center[3 * v + size_t(a)] = float(c[a]);
    }
  }
  return t;
}

FragmentTargets fragment_targets(const synth::SynthScene& scene, const pipeline::FragmentInputs& in,
                                 const pipeline::FragmentOutputs& out, const FragmentTargetOptions& options) {
  if (out.levels.empty()) throw Error(std::string(kOp) + ": the fragment outputs have no levels");
  std::vector<LevelVoxels> levels;
  for (const auto& level : out.levels) levels.push_back(download_level(level.voxels));
  return fragment_targets(scene, in.grid, levels.back(), levels, in.occupancy, options);
}

}  // namespace uniplane::host::training
