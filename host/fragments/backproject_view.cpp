#include "host/fragments/backproject_view.h"

namespace uniplane::host {

ops::BackprojectView backproject_view(const Eigen::Matrix3d& K, const Eigen::Matrix4d& camera_to_world,
                                      double factor) {
  Eigen::Matrix3d scaled = K;
  scaled.topRows<2>() /= factor;
  const Eigen::Matrix4d w2c = camera_to_world.inverse();
  ops::BackprojectView v;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v.K[size_t(3 * r + c)] = scaled(r, c);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) v.world_to_camera[size_t(4 * r + c)] = w2c(r, c);
  return v;
}

}  // namespace uniplane::host
