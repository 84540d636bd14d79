#include "host/fragments/fragment_volume.h"

#include <cmath>
#include <limits>

#include "engine/util/error.h"

namespace uniplane::host {

std::array<Eigen::Vector3d, 5> view_frustum_points(const CameraView& view, double depth) {
  const double fx = view.K(0, 0), fy = view.K(1, 1), cx = view.K(0, 2), cy = view.K(1, 2);
  const double w = view.width, h = view.height;
  const Eigen::Matrix3d R = view.pose.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = view.pose.topRightCorner<3, 1>();
  auto corner = [&](double u, double v) {
    return Eigen::Vector3d(R * Eigen::Vector3d((u - cx) * depth / fx, (v - cy) * depth / fy, depth) + t);
  };
  return {t, corner(0, 0), corner(0, h), corner(w, 0), corner(w, h)};
}

Bounds3 frustum_union(const std::vector<CameraView>& views, double depth) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Bounds3 b{Eigen::Vector3d::Constant(inf), Eigen::Vector3d::Constant(-inf)};
  for (const auto& v : views)
    for (const auto& p : view_frustum_points(v, depth)) {
      b.min = b.min.cwiseMin(p);
      b.max = b.max.cwiseMax(p);
    }
  return b;
}

VolumePlacement place_fragment_volume(const Bounds3& frustums, const FragmentConfig& config) {
  if (!frustums.min.allFinite() || !frustums.max.allFinite())
    throw Error("place_fragment_volume: the frustum bounds are not finite (no views?)");
  const Eigen::Vector3d grid(config.grid_origin_m[0], config.grid_origin_m[1], config.grid_origin_m[2]);
  const Eigen::Vector3d centre_m(0.5 * (frustums.min.x() + frustums.max.x()),
                                 0.5 * (frustums.min.y() + frustums.max.y()), config.volume_floor_z_m);
  const Eigen::Vector3d centre = (centre_m - grid) / config.voxel_size_m;
  const double snap = config.snap_voxels;
  VolumePlacement out;
  // std::nearbyint rounds half to even in the default rounding mode, like torch.round.
  out.origin_voxels.x() =
      static_cast<int>(std::nearbyint(centre.x() / snap) * snap) - config.volume_voxels[0] / 2;
  out.origin_voxels.y() =
      static_cast<int>(std::nearbyint(centre.y() / snap) * snap) - config.volume_voxels[1] / 2;
  out.origin_voxels.z() = static_cast<int>(std::floor(centre.z() / snap) * snap);
  out.origin_m = out.origin_voxels.cast<double>() * config.voxel_size_m + grid;
  return out;
}

SceneVolume scene_volume(const std::vector<CameraView>& views, const FragmentConfig& config,
                         size_t max_views) {
  if (views.empty()) throw Error("scene_volume: no views");
  std::vector<CameraView> chosen;
  if (views.size() > max_views && max_views > 1) {
    // numpy.linspace(0, n - 1, max_views).astype(int32): k * step, the last one exactly n - 1.
    const double step = static_cast<double>(views.size() - 1) / static_cast<double>(max_views - 1);
    for (size_t k = 0; k + 1 < max_views; ++k)
      chosen.push_back(views[static_cast<size_t>(static_cast<double>(k) * step)]);
    chosen.push_back(views.back());
  } else {
    chosen = views;
  }
  Bounds3 b = frustum_union(chosen, config.frustum_depth_m);
  b.max = b.max.cwiseMax(Eigen::Vector3d::Zero());  // generate_gt.py starts the upper bound at 0
  SceneVolume out;
  out.origin_m = b.min;
  for (int a = 0; a < 3; ++a)
    out.dim[a] = static_cast<int>(std::nearbyint((b.max[a] - b.min[a]) / config.voxel_size_m));
  return out;
}

}  // namespace uniplane::host
