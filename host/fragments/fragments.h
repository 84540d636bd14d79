// Cutting a posed video into fragments: keyframes, groups of views_per_fragment consecutive keyframes
// (non-overlapping), and each group's voxel volume placed as PlanarRecon places it.
#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

#include "host/fragments/fragment_config.h"
#include "host/fragments/fragment_volume.h"
#include "host/io/scene.h"

namespace uniplane::host {

struct Fragment {
  int id = 0;
  std::vector<size_t> frames;  // indices into the views (Scene::frames), all keyframes, in order
  bool partial = false;        // fewer than views_per_fragment keyframes (kept tail)
  Bounds3 frustums;            // union of the views' frustums cut at frustum_depth_m
  VolumePlacement volume;      // voxel (0,0,0)
  std::array<int, 3> volume_voxels = {0, 0, 0};
  double voxel_size_m = 0;
};

struct FragmentPlan {
  std::vector<size_t> keyframes;  // indices into the views
  std::vector<Fragment> fragments;
  size_t dropped_keyframes = 0;  // trailing keyframes in no fragment (PlanarRecon drops a partial group)
};

// The plan for views in video order. Validates the config (Error naming the field).
FragmentPlan plan_fragments(const std::vector<CameraView>& views, const FragmentConfig& config);

// The scene's frames as views (pose, colour K, colour image size).
std::vector<CameraView> camera_views(const Scene& scene);

}  // namespace uniplane::host
