#include "host/eval/point_sampling.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/util/error.h"

namespace uniplane::host {

namespace {

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }  // [0, 1)

 private:
  uint64_t state_;
};

double triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

}  // namespace

double mesh_area(const std::vector<Eigen::Vector3d>& vertices, const std::vector<Eigen::Vector3i>& faces) {
  double a = 0.0;
  for (const auto& f : faces) a += triangle_area(vertices[f[0]], vertices[f[1]], vertices[f[2]]);
  return a;
}

std::vector<Eigen::Vector3d> sample_surface(const std::vector<Eigen::Vector3d>& vertices,
                                            const std::vector<Eigen::Vector3i>& faces, size_t count,
                                            uint64_t seed) {
  std::vector<double> cumulative(faces.size());
  double total = 0.0;
  for (size_t i = 0; i < faces.size(); ++i) {
    total += triangle_area(vertices[faces[i][0]], vertices[faces[i][1]], vertices[faces[i][2]]);
    cumulative[i] = total;
  }
  if (!(total > 0.0)) throw Error("sample_surface: the mesh has no surface area");
  SplitMix64 rng(seed);
  std::vector<Eigen::Vector3d> points;
  points.reserve(count);
  for (size_t s = 0; s < count; ++s) {
    const double pick = rng.uniform() * total;
    size_t t = size_t(std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin());
    t = std::min(t, faces.size() - 1);
    const auto& f = faces[t];
    // Square-root warping makes (r1, r2) uniform over the triangle.
    const double r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
    points.push_back((1.0 - r1) * vertices[f[0]] + r1 * (1.0 - r2) * vertices[f[1]] +
                     r1 * r2 * vertices[f[2]]);
  }
  return points;
}

std::vector<Eigen::Vector3d> voxel_downsample(const std::vector<Eigen::Vector3d>& points, double voxel) {
  if (!(voxel > 0.0)) throw Error("voxel_downsample: the voxel size must be > 0");
  if (points.empty()) return {};
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector3d origin = lo - Eigen::Vector3d::Constant(0.5 * voxel);
  constexpr double kCells = double(1u << 21);
  if (((hi - origin) / voxel).maxCoeff() >= kCells) {
    std::ostringstream s;
    s << "voxel_downsample: the cloud spans " << (hi - lo).maxCoeff() << " m, too large for " << voxel
      << " m cells (at most 2^21 per axis)";
    throw Error(s.str());
  }
  std::vector<std::pair<uint64_t, uint32_t>> keyed(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d c = ((points[i] - origin) / voxel).array().floor();
    const uint64_t key = (uint64_t(c.x()) << 42) | (uint64_t(c.y()) << 21) | uint64_t(c.z());
    keyed[i] = {key, uint32_t(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<Eigen::Vector3d> out;
  for (size_t i = 0; i < keyed.size();) {
    size_t j = i;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (; j < keyed.size() && keyed[j].first == keyed[i].first; ++j) sum += points[keyed[j].second];
    out.push_back(sum / double(j - i));
    i = j;
  }
  return out;
}

}  // namespace uniplane::host
