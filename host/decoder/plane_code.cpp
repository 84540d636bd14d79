#include "host/decoder/plane_code.h"

#include <Eigen/Core>

#include <cmath>
#include <string>

#include "engine/util/error.h"

namespace uniplane::decoder {

std::vector<float> plane_code(std::span<const float> positions, std::span<const float> normal,
                              std::span<const float> offset, std::span<const float> center,
                              const std::array<double, 3>& volume_centre, const PlaneCodeOptions& o) {
  const size_t n = offset.size();
  if (positions.size() != 3 * n || normal.size() != 3 * n || center.size() != 3 * n)
    throw Error("plane code: " + std::to_string(n) + " offsets but " + std::to_string(positions.size()) +
                " position, " + std::to_string(normal.size()) + " normal and " +
                std::to_string(center.size()) + " centre values (need 3 per voxel)");
  const Eigen::Vector3d m(volume_centre[0], volume_centre[1], volume_centre[2]);
  const double r2 = std::sqrt(2.0);
  std::vector<float> out(n * size_t(kPlaneCodeChannels), 0.0f);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d x =
        Eigen::Vector3d(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]) - m;
    const Eigen::Vector3d a(normal[3 * i], normal[3 * i + 1], normal[3 * i + 2]);
    const Eigen::Vector3d c(center[3 * i], center[3 * i + 1], center[3 * i + 2]);
    if (!x.allFinite() || !a.allFinite() || !c.allFinite() || !std::isfinite(offset[i]))
      throw Error("plane code: voxel " + std::to_string(i) + " has a non-finite position or prediction");
    float* k = out.data() + i * size_t(kPlaneCodeChannels);
    k[13] = 1.0f;
    const double len = a.norm();
    if (len < 1e-6) continue;
    const Eigen::Vector3d u = a / len;
    const Eigen::Vector3d q = x + o.offset_scale_m * double(offset[i]) * u;
    const Eigen::Vector3d du = -u.dot(q) * u;
    const Eigen::Vector3d vote = o.centre_weight * (x + c);
    const double v[12] = {u.x() * u.x(),
                          u.y() * u.y(),
                          u.z() * u.z(),
                          r2 * u.x() * u.y(),
                          r2 * u.x() * u.z(),
                          r2 * u.y() * u.z(),
                          du.x(),
                          du.y(),
                          du.z(),
                          vote.x(),
                          vote.y(),
                          vote.z()};
    double sq = 0;
    for (int j = 0; j < 12; ++j) {
      k[j] = float(v[j]);
      sq += v[j] * v[j];
    }
    k[12] = float(sq);
  }
  return out;
}

}  // namespace uniplane::decoder
