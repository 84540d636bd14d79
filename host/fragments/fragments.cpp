#include "host/fragments/fragments.h"

#include <algorithm>
#include <cstddef>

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
    last_completed_ = o.completed;
    if (config_.first_frame_after_fragment_is_keyframe) selector_.restart();
  }
  return o;
}

FragmentPlanner::Tail FragmentPlanner::take_tail() {
  Tail tail;
  if (!group_.empty() && config_.fill_partial_tail) {
    const size_t missing = size_t(config_.views_per_fragment) - group_.size();
    tail.borrowed = std::min(missing, last_completed_.size());
    tail.frames.assign(last_completed_.end() - std::ptrdiff_t(tail.borrowed), last_completed_.end());
  }
  tail.frames.insert(tail.frames.end(), group_.begin(), group_.end());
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
  auto add = [&](std::vector<size_t> frames, size_t shared) {
    std::vector<CameraView> subset;
    for (size_t i : frames) subset.push_back(views[i]);
    plan.fragments.push_back(
        make_fragment(static_cast<int>(plan.fragments.size()), std::move(frames), subset, config));
    plan.fragments.back().shared_keyframes = shared;
  };
  for (size_t i = 0; i < views.size(); ++i) {
    FragmentPlanner::Offer o = planner.offer(i, views[i].pose);
    if (o.keyframe) plan.keyframes.push_back(i);
    if (!o.completed.empty()) add(std::move(o.completed), 0);
  }
  FragmentPlanner::Tail tail = planner.take_tail();
  if (tail.frames.size() > tail.borrowed) {
    if (config.keep_partial_tail)
      add(std::move(tail.frames), tail.borrowed);
    else
      plan.dropped_keyframes = tail.frames.size() - tail.borrowed;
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
