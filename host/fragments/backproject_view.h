// The back-projection camera (engine/ops/backproject.h) of a posed view, for a feature map 1/factor the
// size of the image: fx, fy, cx, cy divided by factor (PlanarRecon's scaling of K per level) and
// world-to-camera the inverse of the camera-to-world pose.
#pragma once

#include <Eigen/Dense>

#include "engine/ops/backproject.h"

namespace uniplane::host {

ops::BackprojectView backproject_view(const Eigen::Matrix3d& K, const Eigen::Matrix4d& camera_to_world,
                                      double factor = 1);

}  // namespace uniplane::host
