// The multi-view term on the planes' geometry (host/refine/multiview_consistency.h): two views of a
// textured plane rendered analytically; the term is smallest at the true plane, and its gradient to the
// normal and offset matches central finite differences of its loss (odd image sizes, fixed pattern); the
// exposure gain, the partner's occlusion test and the Gauss-Newton system agree with their definitions.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <cmath>

#include "host/planes/polygon_triangulation.h"
#include "host/refine/multiview_consistency.h"

namespace uniplane::host {
namespace {

constexpr int64_t kW = 41, kH = 31;

// The true plane z = 3 (n = (0, 0, 1), d = -3) with a smooth colour pattern, seen by two cameras looking
// along +z, the second 0.4 m to the right and turned 4° about y.
RefineViews two_views(double brighter = 1.0) {
  RefineViews v;
  v.width = kW;
  v.height = kH;
  v.frames = {0, 1};
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(4.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d centres[2] = {{0, 0, 0}, {0.4, 0.05, 0}};
  const Eigen::Matrix3d rots[2] = {Eigen::Matrix3d::Identity(), turn};
  for (int c = 0; c < 2; ++c) {
    for (float k : {40.0f, 40.0f, 20.0f, 15.0f}) v.intrinsics.push_back(k);
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k)
        v.poses.push_back(r == 3 ? float(k == 3) : k == 3 ? float(centres[c][r]) : float(rots[c](r, k)));
    for (int64_t y = 0; y < kH; ++y)
      for (int64_t x = 0; x < kW; ++x) {
        const Eigen::Vector3d dir =
            rots[c] * Eigen::Vector3d((double(x) - 20) / 40, (double(y) - 15) / 40, 1);
        const Eigen::Vector3d X = centres[c] + (3 - centres[c].z()) / dir.z() * dir;
        // The second view's exposure is `brighter` times the first's.
        const double e = c == 1 ? brighter : 1.0;
        v.images.push_back(float(e * (0.5 + 0.3 * std::sin(9.1 * X.x()) * std::cos(7.3 * X.y()))));
        v.images.push_back(float(e * (0.5 + 0.2 * std::cos(8.7 * X.x() + 5.9 * X.y()))));
        v.images.push_back(float(e * (0.4 + 0.3 * std::sin(6.3 * X.x() - 8.9 * X.y()))));
      }
  }
  return v;
}

PlaneParams plane(double tilt_x, double tilt_y, double d) {
  PlaneParams p;
  p.ids = {0};
  const Eigen::Vector3d n = Eigen::Vector3d(tilt_x, tilt_y, 1).normalized();
  p.normals = {float(n.x()), float(n.y()), float(n.z())};
  p.offsets = {float(d)};
  return p;
}

TEST(MultiViewConsistency, SmallestAtTheTruthAndGradientMatchesFiniteDifferences) {
  const RefineViews views = two_views();
  const MultiViewConsistency mv(views, {.blur_px = 1.0, .robust_scale = 1.0});
  const std::vector<int32_t> ids(size_t(kW * kH), 0);
  const auto truth = mv.evaluate(0, 1, ids, plane(0, 0, -3));
  const auto off = mv.evaluate(0, 1, ids, plane(0.04, -0.03, -3.3));
  EXPECT_GT(truth.pixels, kW * kH / 2);
  EXPECT_LT(truth.loss, 0.2 * off.loss);
  // A gradient step moves the offset back toward -3 (d was too small: dL/dd < 0).
  EXPECT_LT(off.doffsets[0], 0.0f);

  const PlaneParams p = plane(0.04, -0.03, -3.3);
  const auto at = mv.evaluate(0, 1, ids, p);
  const double h = 2e-4;
  const auto fd = [&](std::vector<float> PlaneParams::*field, size_t k) {
    PlaneParams up = p, down = p;
    (up.*field)[k] += float(h);
    (down.*field)[k] -= float(h);
    const double step = double((up.*field)[k]) - double((down.*field)[k]);
    return (mv.evaluate(0, 1, ids, up).loss - mv.evaluate(0, 1, ids, down).loss) / step;
  };
  const double want_d = fd(&PlaneParams::offsets, 0);
  EXPECT_NEAR(at.doffsets[0], want_d, 0.03 * std::abs(want_d));
  for (size_t k = 0; k < 3; ++k) {
    const double want = fd(&PlaneParams::normals, k);
    EXPECT_NEAR(at.dnormals[k], want, 0.03 * std::abs(want) + 0.01 * std::abs(want_d)) << "n" << k;
  }
}

TEST(MultiViewConsistency, PixelsWithoutAPlaneOrOutsideThePartnerAreSkipped) {
  const RefineViews views = two_views();
  const MultiViewConsistency mv(views, {});
  const auto none = mv.evaluate(0, 1, std::vector<int32_t>(size_t(kW * kH), -1), plane(0, 0, -3));
  EXPECT_EQ(none.pixels, 0);
  EXPECT_EQ(none.loss, 0.0);
  EXPECT_EQ(none.doffsets[0], 0.0f);
  // A plane behind the cameras: no hit, nothing used.
  const auto behind = mv.evaluate(0, 1, std::vector<int32_t>(size_t(kW * kH), 0), plane(0, 0, 3));
  EXPECT_EQ(behind.pixels, 0);
}

TEST(MultiViewConsistency, ExposureGainIsCompensated) {
  // The partner 25% brighter: with the gain the truth stays a near-perfect match (gain ≈ 1 / 1.25),
  // without it every pixel disagrees.
  const RefineViews views = two_views(1.25);
  const std::vector<int32_t> ids(size_t(kW * kH), 0);
  const auto with =
      MultiViewConsistency(views, {.blur_px = 1.0, .robust_scale = 1.0}).evaluate(0, 1, ids, plane(0, 0, -3));
  const auto without =
      MultiViewConsistency(views, {.blur_px = 1.0, .robust_scale = 1.0, .compensate_exposure = false})
          .evaluate(0, 1, ids, plane(0, 0, -3));
  for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(with.gain[size_t(ch)], 1 / 1.25, 0.01) << ch;
  for (double g : without.gain) EXPECT_EQ(g, 1.0);
  EXPECT_LT(with.loss, 0.05 * without.loss);
}

TEST(MultiViewConsistency, PartnerPixelsOfAnotherPlaneAreSkipped) {
  const RefineViews views = two_views();
  const MultiViewConsistency mv(views, {.blur_px = 1.0});
  const std::vector<int32_t> ids(size_t(kW * kH), 0);
  // The partner shows plane 0 on its left half only (x < 20): pixels landing right of that are dropped.
  std::vector<int32_t> partner(size_t(kW * kH), 0);
  for (int64_t y = 0; y < kH; ++y)
    for (int64_t x = 20; x < kW; ++x) partner[size_t(y * kW + x)] = 1;
  const auto all = mv.evaluate(0, 1, ids, plane(0, 0, -3));
  const auto left = mv.evaluate(0, 1, ids, plane(0, 0, -3), &partner);
  EXPECT_GT(left.pixels, 0);
  EXPECT_LT(left.pixels, all.pixels * 3 / 4);
}

TEST(MultiViewConsistency, GaussNewtonSystemMatchesTheGradient) {
  // JᵀWr in (α, β, γ) is half the gradient of the summed ρ along those coordinates: γ moves d, α and β
  // turn n along the given directions about the pivot (d = h - n·c).
  const RefineViews views = two_views();
  const MultiViewConsistency mv(views, {.blur_px = 1.0, .robust_scale = 0.01});
  const std::vector<int32_t> ids(size_t(kW * kH), 0);
  const PlaneParams p = plane(0.04, -0.03, -3.3);
  const Eigen::Vector3d n(p.normals[0], p.normals[1], p.normals[2]), c(0.1, -0.2, 3.2);
  const auto [e1, e2] = plane_basis(n);
  EXPECT_NEAR(e1.dot(n), 0.0, 1e-12);
  EXPECT_NEAR(e2.dot(n), 0.0, 1e-12);
  EXPECT_NEAR(e1.cross(e2).dot(n), 1.0, 1e-6);  // n is float
  const std::vector<double> frame = {c.x(), c.y(), c.z(), e1.x(), e1.y(), e1.z(), e2.x(), e2.y(), e2.z()};
  const auto t = mv.evaluate(0, 1, ids, p, nullptr, &frame);
  ASSERT_EQ(t.jtr.size(), 3u);
  ASSERT_EQ(t.jtj.size(), 9u);
  EXPECT_EQ(t.plane_pixels[0], t.pixels);
  EXPECT_NEAR(t.plane_loss[0] / double(3 * t.pixels), t.loss, 1e-9);
  // The gradient of the mean loss (Term::dnormals, doffsets: checked by finite differences above),
  // scaled to the sum: 3·pixels·dL = 2 JᵀWr.
  const double scale = 3.0 * double(t.pixels) / 2.0;
  const Eigen::Vector3d gn(t.dnormals[0], t.dnormals[1], t.dnormals[2]);
  const double gd = t.doffsets[0];
  const double want[3] = {scale * (gn.dot(e1) - gd * e1.dot(c)), scale * (gn.dot(e2) - gd * e2.dot(c)),
                          scale * gd};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(t.jtr[size_t(k)], want[k], 1e-3 * std::abs(want[k]) + 1e-9) << k;
  // JᵀWJ is symmetric and positive semi-definite.
  const Eigen::Matrix3d H = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(t.jtj.data());
  EXPECT_LT((H - H.transpose()).norm(), 1e-9 * H.norm());
  EXPECT_GT(H.ldlt().vectorD().minCoeff(), -1e-9 * H.norm());
  EXPECT_GT(H.trace(), 0.0);
}

}  // namespace
}  // namespace uniplane::host
