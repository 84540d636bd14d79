// The half of a fragment's training targets that does not depend on where each voxel's plane comes from
// (the generator's exact planes, fragment_targets.h, or a labelled GT mesh, mesh_targets.h): per-level
// occupancy from the occupancy ground truth, the compact GT plane numbering and the per-voxel normal,
// offset and centre targets, with FragmentTargets' contract (fragment_targets.h).
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "host/training/fragment_targets.h"

namespace uniplane::host::training {

// A source plane: n·x + d = 0 with |n| = 1, in the fragment grid's frame; `id` is what
// FragmentTargets::scene_plane reports for it.
struct TargetPlane {
  int id = -1;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;
};

// Position of finest-resolution voxel c: grid origin + c · voxel size (FragmentOutputs::positions).
Eigen::Vector3d voxel_position(const ops::FragmentGrid& grid, const std::array<int32_t, 3>& c);

bool has_occupancy_stride(const std::vector<ops::OccupancyLevel>& occupancy, int stride);

// Per level, 1 for a voxel occupied at the level's stride, else 0. Throws Error (prefixed by `op`) when a
// level's stride has no ground truth.
std::vector<std::vector<float>> occupancy_targets(const ops::FragmentGrid& grid,
                                                  const std::vector<LevelVoxels>& levels,
                                                  const std::vector<ops::OccupancyLevel>& occupancy,
                                                  const std::string& op);

// Fills t's plane fields from source[v], the index into `planes` of finest voxel v's plane or −1:
// planes with fewer than min_plane_voxels voxels are dropped (their voxels −1), the rest numbered
// 0..Ngt−1 in the order of `planes`; normal = the plane's n, offset = −(n·x + d) / offset_scale_m, centre =
// (centroid of the plane's voxels) − x; zeros for voxels without a plane.
void assign_plane_targets(FragmentTargets& t, const ops::FragmentGrid& grid, const LevelVoxels& finest,
                          const std::vector<int>& source, const std::vector<TargetPlane>& planes,
                          int64_t min_plane_voxels, double offset_scale_m);

// Every level's voxel coordinates of a pipeline run, coarsest first (downloads: their producers must have
// finished, as run_fragment guarantees).
std::vector<LevelVoxels> output_level_voxels(const pipeline::FragmentOutputs& out);

}  // namespace uniplane::host::training
