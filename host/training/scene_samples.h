// Training samples from real RGB-D scenes: a scene's fragments (pipeline::plan_scene) whose volume holds
// GT planes, and per fragment the pipeline's inputs with the occupancy ground truth fused from the
// fragment's depth, so run_fragment can keep by the truth (RunOptions::keep_by_truth) and
// mesh_fragment_targets (mesh_targets.h) can label the voxels it kept.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/vk/context.h"
#include "host/fragments/fragment_occupancy.h"
#include "host/pipeline/pipeline.h"
#include "host/training/mesh_targets.h"

namespace uniplane::host::training {

struct RealFragmentSample {
  // Images, views and grid (pipeline::scene_fragment_inputs), occupancy at the options' strides.
  pipeline::FragmentInputs inputs;
  int fragment = 0;             // Fragment::id
  int gt_planes_in_volume = 0;  // GT planes with a labelled vertex inside the fragment's volume
};

// The fragment's inputs at width x height with its occupancy ground truth (fragment_occupancy). The
// options' strides must hold 1 (the targets' finest level) and should hold every level stride of the
// pipeline (coarse_to_fine.strides: 4, 2, 1 by default, the default {1, 2, 4} here); their centre_samples
// must match the pipeline's CoarseToFineOptions::centre_samples. Throws Error naming the scene when it has
// no depth, and for strides without 1.
RealFragmentSample real_fragment_sample(vk::Context& ctx, const host::Scene& scene,
                                        const host::Fragment& fragment, const PlaneMeshGT& gt, int width,
                                        int height, const host::FragmentOccupancyOptions& options = {});

struct TrainableFragmentOptions {
  // A fragment is trainable when a GT plane has at least this many labelled vertices inside its volume
  // (the box origin .. origin + dims · voxel).
  int64_t min_plane_points = 10;
};

// GT planes with at least min_plane_points labelled vertices inside the fragment's volume.
int gt_planes_in_volume(const PlaneMeshGT& gt, const host::Fragment& fragment, int64_t min_plane_points = 1);

// Indices into plan.plan.fragments of the trainable fragments, in order. Throws Error naming the scene
// when it has no depth (no occupancy ground truth), no fragment, or no fragment holds a GT plane.
std::vector<size_t> trainable_fragments(const pipeline::ScenePlan& plan, const PlaneMeshGT& gt,
                                        const TrainableFragmentOptions& options = {});

struct TrainableScene {
  pipeline::ScenePlan plan;
  PlaneMeshGT gt;                 // in the plan's aligned frame
  std::vector<size_t> fragments;  // trainable_fragments
};

// plan_scene(dir), the GT of gt_dir moved into its aligned frame (gt_frame_to_aligned, load_plane_mesh_gt),
// and its trainable fragments. Errors as those functions.
TrainableScene plan_trainable_scene(const std::string& dir, const std::string& gt_dir,
                                    const host::SceneReadOptions& read = {},
                                    const host::FragmentConfig& fragments = {},
                                    const TrainableFragmentOptions& options = {});

}  // namespace uniplane::host::training
