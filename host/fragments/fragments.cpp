#include "host/fragments/fragments.h"

#include "host/fragments/fragment_planner.h"

namespace uniplane::host {

FragmentPlanner::FragmentPlanner(const FragmentConfig& config) : config_(config), selector_(config) {
  validate(config);
}

FragmentPlanner::Offer FragmentPlanner::offer(size_t index, const Eigen::Matrix4d& camera_to_world) {
  Offer o;
  if (!selector_.offer(camera_to_world)) return o;
  o.keyframe = true;
  group_.push_back(index);
  if (static_cast<int>(group_.size()) == config_.views_per_fragment) {
    o.completed = std::move(group_);
    group_.clear();
    if (config_.first_frame_after_fragment_is_keyframe) selector_.restart();
  }
  return o;
}

std::vector<size_t> FragmentPlanner::take_tail() {
  std::vector<size_t> tail = std::move(group_);
  group_.clear();
  return tail;
}

Fragment make_fragment(int id, std::vector<size_t> frames, const std::vector<CameraView>& views,
                       const FragmentConfig& config) {
  Fragment f;
  f.id = id;
  f.partial = static_cast<int>(frames.size()) < config.views_per_fragment;
  f.frames = std::move(frames);
  f.frustums = frustum_union(views, config.frustum_depth_m);
  f.volume = place_fragment_volume(f.frustums, config);
  f.volume_voxels = config.volume_voxels;
  f.voxel_size_m = config.voxel_size_m;
  return f;
}

FragmentPlan plan_fragments(const std::vector<CameraView>& views, const FragmentConfig& config) {
  FragmentPlanner planner(config);
  FragmentPlan plan;
  auto add = [&](std::vector<size_t> frames) {
    std::vector<CameraView> subset;
    for (size_t i : frames) subset.push_back(views[i]);
    plan.fragments.push_back(
        make_fragment(static_cast<int>(plan.fragments.size()), std::move(frames), subset, config));
  };
  for (size_t i = 0; i < views.size(); ++i) {
    FragmentPlanner::Offer o = planner.offer(i, views[i].pose);
    if (o.keyframe) plan.keyframes.push_back(i);
    if (!o.completed.empty()) add(std::move(o.completed));
  }
  std::vector<size_t> tail = planner.take_tail();
  if (!tail.empty()) {
    if (config.keep_partial_tail)
      add(std::move(tail));
    else
      plan.dropped_keyframes = tail.size();
  }
  return plan;
}

std::vector<CameraView> camera_views(const Scene& scene) {
  std::vector<CameraView> views;
  views.reserve(scene.frames.size());
  for (const auto& f : scene.frames) views.push_back({f.pose, f.K, scene.width, scene.height});
  return views;
}

}  // namespace uniplane::host
