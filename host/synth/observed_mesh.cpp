#include "host/synth/observed_mesh.h"

#include <Eigen/Dense>

#include <cmath>

#include "engine/util/error.h"

namespace uniplane::host::synth {

ObservedVertices::ObservedVertices(const PlaneSet& set, ObservationOptions options)
    : set_(set), options_(options) {
  seen_.reserve(set.planes.size());
  for (const Plane& p : set.planes) seen_.emplace_back(p.vertices.size(), uint8_t(0));
}

void ObservedVertices::observe(const Eigen::Matrix4d& cam_to_world, const Eigen::Matrix3d& K, int width,
                               int height, std::span<const float> depth) {
  if (width < 1 || height < 1 || depth.size() != size_t(width) * size_t(height))
    throw Error("synth: observed mesh: a depth map of " + std::to_string(depth.size()) + " values for " +
                std::to_string(width) + "x" + std::to_string(height) + " pixels");
  const Eigen::Matrix3d Rt = cam_to_world.topLeftCorner<3, 3>().transpose();
  const Eigen::Vector3d t = cam_to_world.topRightCorner<3, 1>();
  for (size_t p = 0; p < set_.planes.size(); ++p) {
    const auto& vertices = set_.planes[p].vertices;
    auto& seen = seen_[p];
    for (size_t v = 0; v < vertices.size(); ++v) {
      if (seen[v]) continue;
      const Eigen::Vector3d c = Rt * (vertices[v] - t);
      const double z = c.z();
      if (!(z > options_.near_m)) continue;
      const double u = K(0, 0) * c.x() / z + K(0, 2), w = K(1, 1) * c.y() / z + K(1, 2);
      if (!(u > -1.5 && u < width + 0.5 && w > -1.5 && w < height + 0.5)) continue;
      const int px = int(std::lround(u)), py = int(std::lround(w));
      const double tolerance = options_.abs_tolerance_m + options_.rel_tolerance * z;
      for (int dy = -1; dy <= 1 && !seen[v]; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = px + dx, y = py + dy;
          if (x < 0 || y < 0 || x >= width || y >= height) continue;
          const float d = depth[size_t(y) * size_t(width) + size_t(x)];
          if (d > 0 && std::abs(double(d) - z) <= tolerance) {
            seen[v] = 1;
            break;
          }
        }
    }
  }
}

PlaneSet ObservedVertices::observed_part() const {
  PlaneSet out;
  for (size_t p = 0; p < set_.planes.size(); ++p) {
    const Plane& in = set_.planes[p];
    const auto& seen = seen_[p];
    Plane plane = in;
    plane.vertices.clear();
    plane.faces.clear();
    std::vector<int> remap(in.vertices.size(), -1);
    for (const Eigen::Vector3i& f : in.faces) {
      if (!seen[size_t(f[0])] || !seen[size_t(f[1])] || !seen[size_t(f[2])]) continue;
      Eigen::Vector3i g;
      for (int k = 0; k < 3; ++k) {
        int& r = remap[size_t(f[k])];
        if (r < 0) {
          r = int(plane.vertices.size());
          plane.vertices.push_back(in.vertices[size_t(f[k])]);
        }
        g[k] = r;
      }
      plane.faces.push_back(g);
    }
    if (!plane.faces.empty()) out.planes.push_back(std::move(plane));
  }
  return out;
}

double ObservedVertices::observed_fraction() const {
  size_t seen = 0, all = 0;
  for (const auto& s : seen_) {
    all += s.size();
    for (uint8_t b : s) seen += b;
  }
  return all == 0 ? 0.0 : double(seen) / double(all);
}

}  // namespace uniplane::host::synth
