#include "host/training/fragment_targets.h"

#include <cmath>
#include <limits>
#include <string>

#include "engine/util/error.h"
#include "host/pipeline/pipeline.h"
#include "host/training/target_assembly.h"
#include "host/volume_net/coarse_to_fine.h"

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
  if (o.require_occupied && !has_occupancy_stride(occupancy, 1))
    throw Error(std::string(kOp) + ": require_occupied needs occupancy ground truth at stride 1");

  FragmentTargets t;
  t.occupancy = occupancy_targets(grid, levels, occupancy, kOp);

  // Scene plane of every finest voxel, then the shared numbering and per-voxel targets.
  const volume_net::OracleOccupancy oracle(grid, occupancy);
  const double max_distance = o.max_distance_voxels * grid.voxel_size;
  const double margin = o.polygon_margin_voxels * grid.voxel_size;
  std::vector<int> scene_of(finest.coords.size(), -1);
  for (size_t v = 0; v < scene_of.size(); ++v) {
    const auto& c = finest.coords[v];
    if (o.require_occupied && !oracle.occupied(1, c[0], c[1], c[2])) continue;
    scene_of[v] = plane_of(scene, voxel_position(grid, c), max_distance, margin);
  }
  std::vector<TargetPlane> planes;
  for (const synth::SynthPlane& p : scene.planes) planes.push_back({p.id, p.normal, p.offset});
  assign_plane_targets(t, grid, finest, scene_of, planes, o.min_plane_voxels, o.offset_scale_m);
  return t;
}

FragmentTargets fragment_targets(const synth::SynthScene& scene, const pipeline::FragmentInputs& in,
                                 const pipeline::FragmentOutputs& out, const FragmentTargetOptions& options) {
  if (out.levels.empty()) throw Error(std::string(kOp) + ": the fragment outputs have no levels");
  const std::vector<LevelVoxels> levels = output_level_voxels(out);
  return fragment_targets(scene, in.grid, levels.back(), levels, in.occupancy, options);
}

}  // namespace uniplane::host::training
