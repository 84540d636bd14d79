#include "host/fragments/scene_summary.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace uniplane::host {
namespace {

std::string vec3(const Eigen::Vector3d& v, int precision = 3) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

}  // namespace

std::string describe_scene(const Scene& scene, const FragmentPlan& plan, const FragmentConfig& config,
                           const SceneSummaryOptions& options) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(3);
  o << "scene:      " << scene.root << "\n";
  o << "layout:     " << layout_name(scene.layout) << (options.layout_forced ? " (forced)" : " (detected)")
    << "\n";
  o << "frames:     " << scene.size() << " (" << scene.skipped.size() << " skipped)";
  if (!scene.frames.empty())
    o << ", ids " << scene.frames.front().id << " .. " << scene.frames.back().id << ", t "
      << scene.frames.front().timestamp_s << " .. " << scene.frames.back().timestamp_s << " s";
  o << "\n";
  o << "images:     colour " << scene.width << "x" << scene.height;
  if (scene.has_depth())
    o << ", depth " << scene.depth_width << "x" << scene.depth_height << " ("
      << scene.depth_encoding.metres_per_unit << " m per unit"
      << (scene.depth_encoding.max_value_invalid ? ", 65535 = none" : "") << ")";
  else
    o << ", no depth";
  o << "\n";
  if (!scene.frames.empty()) {
    const Eigen::Matrix3d& K = scene.frames.front().K;
    o.precision(2);
    o << "K:          fx " << K(0, 0) << "  fy " << K(1, 1) << "  cx " << K(0, 2) << "  cy " << K(1, 2)
      << (scene.intrinsics_source.empty() ? "" : " (from " + scene.intrinsics_source + ")") << "\n";
    o.precision(3);
  }
  const WorldAlignment& a = scene.alignment;
  o << "up:         " << vec3(a.up_input, 4) << " in the input world, from " << up_source_name(a.up_source);
  o.precision(2);
  o << "; tilt " << a.tilt_deg << " deg\n";
  o.precision(3);
  if (!a.detail.empty()) o << "            " << a.detail << "\n";
  o << "floor:      " << a.floor_source << ", z shift " << a.floor_shift_m << " m\n";
  if (!scene.frames.empty()) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    double path = 0;
    for (size_t i = 0; i < scene.frames.size(); ++i) {
      const Eigen::Vector3d c = scene.frames[i].pose.topRightCorner<3, 1>();
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
      if (i) path += (c - scene.frames[i - 1].pose.topRightCorner<3, 1>()).norm();
    }
    o << "cameras:    centres " << vec3(lo) << " .. " << vec3(hi) << " m (z-up world), path " << path
      << " m\n";
    const auto views = camera_views(scene);
    const Bounds3 b = frustum_union(views, config.frustum_depth_m);
    o << "bounds:     view frustums to " << config.frustum_depth_m << " m: " << vec3(b.min) << " .. "
      << vec3(b.max) << " m\n";
  }
  o.precision(2);
  o << "keyframes:  " << plan.keyframes.size() << " (> " << config.keyframe_min_angle_deg << " deg or > "
    << config.keyframe_min_distance_m << " m):";
  o.precision(3);
  for (size_t k = 0; k < plan.keyframes.size() && k < options.max_listed; ++k)
    o << " " << scene.frames[plan.keyframes[k]].id;
  if (plan.keyframes.size() > options.max_listed) o << " ...";
  o << "\n";
  o << "fragments:  " << plan.fragments.size() << " of " << config.views_per_fragment << " keyframes";
  if (plan.dropped_keyframes) o << " (" << plan.dropped_keyframes << " trailing keyframes in none)";
  o << "; volume " << config.volume_voxels[0] << "x" << config.volume_voxels[1] << "x"
    << config.volume_voxels[2] << " @ " << config.voxel_size_m << " m\n";
  if (options.list_fragments)
    for (size_t i = 0; i < plan.fragments.size() && i < options.max_listed; ++i) {
      const Fragment& f = plan.fragments[i];
      o << "  " << f.id << ": frames " << scene.frames[f.frames.front()].id << " .. "
        << scene.frames[f.frames.back()].id << (f.partial ? " (partial)" : "") << ", volume origin "
        << vec3(f.volume.origin_m) << " m (voxel " << f.volume.origin_voxels.x() << ", "
        << f.volume.origin_voxels.y() << ", " << f.volume.origin_voxels.z() << ")\n";
    }
  if (options.list_fragments && plan.fragments.size() > options.max_listed) o << "  ...\n";
  for (const auto& w : scene.warnings) o << "warning:    " << w << "\n";
  return o.str();
}

}  // namespace uniplane::host
