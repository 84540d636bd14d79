// Per-fragment training targets of a synthetic fragment (host/synth: exact planes known), for the losses
// of losses.h. Everything here is host arrays in the order of the pipeline's outputs (pipeline.h).
//
// Plane of a finest voxel (exact, from the generator's planes, no rendering): voxel x (position
// origin + coords·voxel_size, as FragmentOutputs::positions) lies on scene plane k when
//   |n_k·x + d_k| <= max_distance_voxels · voxel_size, and
//   its projection onto plane k lies inside one of k's convex pieces, or within polygon_margin_voxels ·
//   voxel_size outside one (the band of occupied voxels reaches past a polygon's edge);
// among such planes the nearest (smallest |n·x + d|; ties: the lower scene id) wins. With require_occupied
// only voxels occupied in the stride-1 occupancy ground truth (the TSDF band fused from the rendered depth,
// so only seen surfaces) get a plane. Scene planes with fewer than min_plane_voxels such voxels are dropped
// (their voxels −1), the rest are numbered 0..Ngt−1 in increasing scene id (compact per fragment).
//
// Per GT-plane voxel (PlanarRecon's conventions, host/planes/planes_from_masks.h): normal = the plane's unit
// n as the generator orients it (towards the side the surface is seen from: one sign per plane; losses.h
// reads it sign-free and signs the offset target by the predicted normal); offset o = −(n·x + d) /
// offset_scale_m (the voxel's signed distance is −s·o); centre = (centroid of the plane's GT voxels in this
// fragment) − x, metres. Voxels without a plane get zeros (the losses only read GT-plane voxels).
//
// Occupancy per level: 1 for a level voxel occupied in FragmentInputs::occupancy at the level's stride,
// else 0 (outside the fragment too), in the level's voxel order (CoarseToFineLevel::voxels).
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

#include "engine/ops/tsdf_occupancy.h"
#include "engine/ops/volume.h"
#include "host/synth/synth_scene.h"

namespace uniplane::pipeline {
struct FragmentInputs;
struct FragmentOutputs;
}  // namespace uniplane::pipeline

namespace uniplane::host::training {

struct FragmentTargetOptions {
  double max_distance_voxels = 1.0;    // plane band half-width, in finest voxel sizes (> 0)
  double polygon_margin_voxels = 1.0;  // tolerance outside a piece's edges, in voxel sizes (>= 0)
  bool require_occupied = true;        // only voxels occupied at stride 1 get a plane
  int64_t min_plane_voxels = 4;        // >= 1: smaller planes become −1
  double offset_scale_m = 0.12;        // s (PlanarRecon's distance scale)
};

// One level's voxels: its stride and (N) finest-resolution coordinates (x, y, z).
struct LevelVoxels {
  int stride = 1;
  std::vector<std::array<int32_t, 3>> coords;
};

struct FragmentTargets {
  int num_planes = 0;                         // Ngt
  std::vector<int> scene_plane;               // Ngt: source plane id (SynthPlane::id; mesh_targets.h:
                                              // the GT mesh's plane id) of each compact GT id
  std::vector<Eigen::Vector3d> plane_centre;  // Ngt: centroid of its GT voxels (metres)
  std::vector<int32_t> plane;                 // N finest voxels: compact GT id or −1
  std::vector<float> normal;                  // N·3 unit normal of the voxel's plane (0 where −1)
  std::vector<float> offset;                  // N
  std::vector<float> center;                  // N·3
  std::vector<std::vector<float>> occupancy;  // per level, its voxels: 1 occupied, 0 not
};

// The targets on host arrays: `finest` are the finest level's voxels (stride 1), `levels` every level
// (coarsest first; may be empty) whose strides must each be in `occupancy`. Throws uniplane::Error for a
// bad option, a finest level of stride != 1, a level stride without ground truth, or require_occupied
// without stride-1 ground truth.
FragmentTargets fragment_targets(const synth::SynthScene& scene, const ops::FragmentGrid& grid,
                                 const LevelVoxels& finest, const std::vector<LevelVoxels>& levels,
                                 const std::vector<ops::OccupancyLevel>& occupancy,
                                 const FragmentTargetOptions& options = {});

// The same for a pipeline run: downloads every level's voxel coordinates (their producers must have
// finished, as run_fragment guarantees). in.occupancy must hold every level's stride.
FragmentTargets fragment_targets(const synth::SynthScene& scene, const pipeline::FragmentInputs& in,
                                 const pipeline::FragmentOutputs& out,
                                 const FragmentTargetOptions& options = {});

}  // namespace uniplane::host::training
