// The multi-view alignment of the refinement (host/refine/multiview_align.h) on the device: views of a
// textured square plane rendered analytically, with different exposures; partners are chosen by
// overlap x baseline, and Gauss-Newton brings a tilted, shifted plane back to the truth (the
// rasterizer's front ids deciding which pixels belong to it), and a plane's own loops keep the pixels
// of a recess behind its opening out.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <sstream>

#include "host/planes/polygon_triangulation.h"
#include "host/refine/multiview_align.h"
#include "host/refine/plane_errors.h"
#include "tests/support/test_device.h"

namespace uniplane::host {
namespace {

constexpr int64_t kW = 61, kH = 45;
constexpr double kFocal = 50;

// The plane z = 3 as a 4 m square.
PlaneSet square_plane() {
  PlaneSet set;
  Plane p;
  p.id = 3;
  p.normal = {0, 0, -1};
  p.offset = 3;
  p.polygons = {{{-2, -2, 3}, {2, -2, 3}, {2, 2, 3}, {-2, 2, 3}}};
  p.color = {128, 128, 128};
  mesh_from_polygons(p);
  set.planes = {p};
  return set;
}

// The same plane as the four rectangles around a 1.2 m x 1.2 m opening in its middle.
PlaneSet plane_with_opening() {
  PlaneSet set = square_plane();
  const double e = 2, w = 0.6;
  set.planes[0].polygons = {{{-e, -e, 3}, {e, -e, 3}, {e, -w, 3}, {-e, -w, 3}},
                            {{-e, w, 3}, {e, w, 3}, {e, e, 3}, {-e, e, 3}},
                            {{-e, -w, 3}, {-w, -w, 3}, {-w, w, 3}, {-e, w, 3}},
                            {{w, -w, 3}, {e, -w, 3}, {e, w, 3}, {w, w, 3}}};
  mesh_from_polygons(set.planes[0]);
  return set;
}

// Cameras at x = xs looking along +z, each turned slightly toward the middle; the second and later
// views' exposures differ by up to ±15%. With `recess`, the plane's opening (|x|, |y| < 0.6) shows a
// textured surface that much farther away.
RefineViews views_along(const std::vector<double>& xs, double recess = 0) {
  RefineViews v;
  v.width = kW;
  v.height = kH;
  for (size_t c = 0; c < xs.size(); ++c) {
    v.frames.push_back(int(c));
    const Eigen::Matrix3d R = Eigen::AngleAxisd(-0.1 * xs[c], Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d o(xs[c], 0.03 * double(c), 0);
    for (double k : {kFocal, kFocal, 0.5 * double(kW - 1), 0.5 * double(kH - 1)})
      v.intrinsics.push_back(float(k));
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k)
        v.poses.push_back(r == 3 ? float(k == 3) : k == 3 ? float(o[r]) : float(R(r, k)));
    const double exposure = 1.0 + 0.15 * std::sin(2.0 * double(c));
    for (int64_t y = 0; y < kH; ++y)
      for (int64_t x = 0; x < kW; ++x) {
        const Eigen::Vector3d dir = R * Eigen::Vector3d((double(x) - 0.5 * double(kW - 1)) / kFocal,
                                                        (double(y) - 0.5 * double(kH - 1)) / kFocal, 1);
        Eigen::Vector3d X = o + (3 - o.z()) / dir.z() * dir;
        if (recess > 0 && std::abs(X.x()) < 0.6 && std::abs(X.y()) < 0.6)
          X = o + (3 + recess - o.z()) / dir.z() * dir;
        v.images.push_back(float(exposure * (0.5 + 0.3 * std::sin(5.1 * X.x()) * std::cos(4.3 * X.y()))));
        v.images.push_back(float(exposure * (0.5 + 0.2 * std::cos(4.7 * X.x() + 3.9 * X.y()))));
        v.images.push_back(float(exposure * (0.4 + 0.3 * std::sin(3.3 * X.x() - 4.9 * X.y()))));
      }
  }
  return v;
}

class MultiViewAlign : public test::VkTest {};

TEST_F(MultiViewAlign, PartnersAreTheWidestOverlappingViews) {
  const RefineViews views = views_along({0.0, 0.1, 0.2, 0.7});
  const PlaneSet truth = square_plane();
  const PlaneParams p = plane_params_from_set(truth, {32, 8, 4}, "test");
  const MultiViewConsistency mv(views, {.blur_px = 1.0});
  const auto partners = choose_partners(ctx(), views, {0, 1, 2, 3}, p, mv, {.partners = 2});
  ASSERT_EQ(partners.size(), 4u);
  for (const auto& list : partners) EXPECT_EQ(list.size(), 2u);
  EXPECT_EQ(partners[0][0], 3);  // the widest baseline that still sees the plane
  EXPECT_EQ(partners[3][0], 0);
  EXPECT_EQ(partners[1][0], 3);
}

TEST_F(MultiViewAlign, BringsAPerturbedPlaneBack) {
  const RefineViews views = views_along({-0.4, -0.15, 0.1, 0.35, 0.6});
  const PlaneSet truth = square_plane();
  const PlaneSet moved = perturb_planes(truth, {.normal_deg = 4, .offset_m = 0.08, .shrink = 0.1, .seed = 5});
  PlaneParams p = plane_params_from_set(moved, {32, 8, 4}, "test");
  const MultiViewConsistency mv(views, {.blur_px = 1.0});
  const std::vector<int> train = {0, 1, 2, 3, 4};
  MultiViewAlignOptions o;
  o.iterations = 15;
  const auto partners = choose_partners(ctx(), views, train, p, mv, o);
  std::ostringstream log;
  const MultiViewAlignResult r = align_planes_multiview(ctx(), views, train, partners, mv, o, p, log);
  EXPECT_EQ(r.iterations, 15);
  ASSERT_EQ(r.loss.size(), 15u);
  EXPECT_LT(r.loss.back(), 0.2 * r.loss.front());
  const PlaneSetErrors before = plane_set_errors(moved, truth),
                       after = plane_set_errors(plane_set_from_params(moved, p), truth);
  EXPECT_NEAR(before.normal_deg, 4.0, 1e-3);
  EXPECT_NEAR(before.offset_m, 0.08, 1e-4);
  EXPECT_LT(after.normal_deg, 0.3);
  EXPECT_LT(after.offset_m, 0.005);
  EXPECT_NE(log.str().find("multi-view alignment 15/15"), std::string::npos);
}

TEST_F(MultiViewAlign, OpeningsInTheFootprintAreLeftOut) {
  // A 40 cm deep recess behind the plane's opening, which its convex boundary covers: with the plane's
  // own loops as footprints the recess is left out and the plane comes back; without them it is pulled
  // toward the recess.
  const RefineViews views = views_along({-0.4, -0.15, 0.1, 0.35, 0.6}, 0.4);
  const PlaneSet truth = plane_with_opening();
  const PlaneSet moved = perturb_planes(truth, {.normal_deg = 3, .offset_m = 0.05, .shrink = 0.0, .seed = 2});
  const std::vector<int> train = {0, 1, 2, 3, 4};
  MultiViewAlignOptions o;
  o.iterations = 15;
  const MultiViewConsistency mv(views, {.blur_px = 1.0});
  const auto run = [&](bool masked) {
    PlaneParams p = plane_params_from_set(moved, {32, 8, 4}, "test");
    const std::vector<PlaneFootprint> footprints = plane_footprints(moved, p);
    EXPECT_EQ(footprints[0].loops.size(), 4u);
    const auto* f = masked ? &footprints : nullptr;
    std::ostringstream log;
    align_planes_multiview(ctx(), views, train, choose_partners(ctx(), views, train, p, mv, o, f), mv, o, p,
                           log, f);
    return plane_set_errors(plane_set_from_params(moved, p), truth);
  };
  const PlaneSetErrors with = run(true), without = run(false);
  EXPECT_LT(with.normal_deg, 0.3);
  EXPECT_LT(with.offset_m, 0.005);
  EXPECT_GT(without.offset_m, 2 * with.offset_m + 0.005) << without.normal_deg << " " << without.offset_m;
}

TEST_F(MultiViewAlign, WithoutEvidenceThePlaneStays) {
  // Uniformly grey frames say nothing about depth: the prior keeps the plane where it started.
  RefineViews views = views_along({-0.4, 0.1, 0.6});
  for (float& c : views.images) c = 0.5f;
  const PlaneSet moved =
      perturb_planes(square_plane(), {.normal_deg = 4, .offset_m = 0.08, .shrink = 0.1, .seed = 5});
  PlaneParams p = plane_params_from_set(moved, {32, 8, 4}, "test");
  const PlaneParams start = p;
  const MultiViewConsistency mv(views, {.blur_px = 1.0});
  MultiViewAlignOptions o;
  o.iterations = 5;
  std::ostringstream log;
  align_planes_multiview(ctx(), views, {0, 1, 2}, choose_partners(ctx(), views, {0, 1, 2}, p, mv, o), mv, o,
                         p, log);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(p.normals[size_t(k)], start.normals[size_t(k)], 1e-6);
  EXPECT_NEAR(p.offsets[0], start.offsets[0], 1e-6);
}

}  // namespace
}  // namespace uniplane::host
