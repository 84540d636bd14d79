// The decoder's plane code (host/decoder/plane_code.h): the same code for every voxel of one plane
// whatever sign each voxel gives its normal, different codes for different planes, the linear form of
// the squared distance, the zero code of a zero normal, and bad input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "engine/util/error.h"
#include "host/decoder/plane_code.h"

namespace uniplane::decoder {
namespace {

struct Voxels {
  std::vector<float> positions, normal, offset, center;
  void add(const Eigen::Vector3d& x, const Eigen::Vector3d& a, double o, const Eigen::Vector3d& c) {
    for (int k = 0; k < 3; ++k) {
      positions.push_back(float(x[k]));
      normal.push_back(float(a[k]));
      center.push_back(float(c[k]));
    }
    offset.push_back(float(o));
  }
};

// Voxel x near the plane n·x + d = 0 with centre g, predicting normal s·len·n (sign s): its offset is
// the signed distance along the predicted normal in units of the scale, its centre vector g − x.
void add_on_plane(Voxels& v, const Eigen::Vector3d& n, double d, const Eigen::Vector3d& g,
                  const Eigen::Vector3d& x, double sign, double len, double scale) {
  const Eigen::Vector3d a = sign * len * n;
  const double signed_distance = n.dot(x) + d;       // along n
  const double o = -sign * signed_distance / scale;  // q = x + s·o·â lands on the plane
  v.add(x, a, o, g - x);
}

TEST(PlaneCode, OnePlaneOneCodeWhateverTheNormalSign) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const PlaneCodeOptions o;
  const std::array<double, 3> centre{1.0, -2.0, 0.5};
  Voxels v;
  const Eigen::Vector3d n1 = Eigen::Vector3d(0.3, -0.8, 0.2).normalized(), g1(1.2, -1.5, 0.7);
  const double d1 = -n1.dot(Eigen::Vector3d(1.0, -2.0, 0.8));
  for (int i = 0; i < 7; ++i) {
    const Eigen::Vector3d x = g1 + Eigen::Vector3d(u(rng), u(rng), u(rng));
    add_on_plane(v, n1, d1, g1, x, i % 2 ? 1.0 : -1.0, 0.5 + std::abs(u(rng)), o.offset_scale_m);
  }
  // A parallel plane 0.3 m away and a perpendicular one.
  add_on_plane(v, n1, d1 + 0.3, g1, g1, 1.0, 1.0, o.offset_scale_m);
  const Eigen::Vector3d n2 = n1.cross(Eigen::Vector3d::UnitZ()).normalized();
  add_on_plane(v, n2, 0.4, g1, g1, -1.0, 2.0, o.offset_scale_m);
  const std::vector<float> k = plane_code(v.positions, v.normal, v.offset, v.center, centre, o);
  ASSERT_EQ(k.size(), size_t(9 * kPlaneCodeChannels));
  auto code = [&](int i) {
    return Eigen::Map<const Eigen::VectorXf>(k.data() + i * kPlaneCodeChannels, kPlaneCodeChannels)
        .cast<double>()
        .eval();
  };
  for (int i = 1; i < 7; ++i) EXPECT_LT((code(i) - code(0)).norm(), 1e-5) << "voxel " << i;
  EXPECT_GT((code(7) - code(0)).norm(), 0.25);
  EXPECT_GT((code(8) - code(0)).norm(), 0.5);
  // The normal part has unit length and the quadratic channel is the squared norm of the rest.
  for (int i = 0; i < 9; ++i) {
    const Eigen::VectorXd c = code(i);
    EXPECT_NEAR(c.head(6).norm(), 1.0, 1e-6);
    EXPECT_NEAR(c[12], c.head(12).squaredNorm(), 1e-4 * (1 + c[12]));
    EXPECT_EQ(c[13], 1.0);
  }
  // −|k − p|² = 2·k·p − |k|² − |p|²: linear in the code, with the query's coefficients.
  const Eigen::VectorXd p = code(0);
  for (int i = 0; i < 9; ++i) {
    const Eigen::VectorXd c = code(i);
    Eigen::VectorXd e = Eigen::VectorXd::Zero(kPlaneCodeChannels);
    e.head(12) = 2 * p.head(12);
    e[12] = -1;
    e[13] = -p.head(12).squaredNorm();
    EXPECT_NEAR(e.dot(c), -(c.head(12) - p.head(12)).squaredNorm(), 1e-4);
  }
}

TEST(PlaneCode, ZeroNormalAndBadInput) {
  Voxels v;
  v.add({0.1, 0.2, 0.3}, {0, 0, 0}, 0.5, {0.1, 0.1, 0.1});
  const std::vector<float> k = plane_code(v.positions, v.normal, v.offset, v.center, {0, 0, 0});
  for (int j = 0; j < 13; ++j) EXPECT_EQ(k[size_t(j)], 0.0f);
  EXPECT_EQ(k[13], 1.0f);
  EXPECT_TRUE(plane_code({}, {}, {}, {}, {0, 0, 0}).empty());
  Voxels bad = v;
  bad.center.pop_back();
  EXPECT_THROW(plane_code(bad.positions, bad.normal, bad.offset, bad.center, {0, 0, 0}), Error);
  bad = v;
  bad.offset[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(plane_code(bad.positions, bad.normal, bad.offset, bad.center, {0, 0, 0}), Error);
}

}  // namespace
}  // namespace uniplane::decoder
