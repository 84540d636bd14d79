// The refinement's plane model (host/refine): a plane set to rasterizer parameters and back (centre,
// principal axis, radial boundary from the polygon), the projection after an optimizer step, the
// perturbation and plane errors of the refinement experiments, and the textured export baked from f_c.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "host/planes/plane_set.h"
#include "host/planes/polygon_triangulation.h"
#include "host/refine/plane_errors.h"
#include "host/refine/plane_params.h"
#include "host/refine/textured_export.h"

namespace uniplane::host {
namespace {

using Eigen::Vector3d;

// A 2 m x 1 m rectangle on the wall x = 1 (normal -x, facing the origin) and a 1 m disc-like octagon on the
// floor.
PlaneSet two_planes() {
  PlaneSet set;
  Plane wall;
  wall.id = 4;
  wall.normal = {-1, 0, 0};
  wall.offset = 1;
  wall.polygons = {{{1, -1, 0.5}, {1, -1, 1.5}, {1, 1, 1.5}, {1, 1, 0.5}}};
  wall.color = {255, 0, 51};
  Plane floor;
  floor.id = 7;
  floor.normal = {0, 0, 1};
  floor.offset = 0;
  floor.polygons.emplace_back();
  for (int k = 0; k < 8; ++k) {
    const double t = 2 * std::numbers::pi * k / 8;
    floor.polygons.back().push_back({0.5 * std::cos(t), 0.5 * std::sin(t), 0});
  }
  for (Plane* p : {&wall, &floor}) mesh_from_polygons(*p);
  set.planes = {wall, floor};
  return set;
}

TEST(RefineModel, ParamsRoundTripTheBoundary) {
  const PlaneSet set = two_planes();
  const PlaneParams p = plane_params_from_set(set, {64, 8, 4}, "test");
  ASSERT_EQ(p.planes(), 2);
  EXPECT_EQ(p.ids, (std::vector<int>{4, 7}));
  // The wall's centre is its middle, its primary axis the long side (±y), its texture its colour.
  EXPECT_NEAR(p.centres[1], 0.0, 1e-6);
  EXPECT_NEAR(p.centres[2], 1.0, 1e-6);
  EXPECT_NEAR(std::abs(p.axes[1]), 1.0, 1e-6);
  EXPECT_NEAR(p.texture[0], 1.0, 1e-6);
  EXPECT_NEAR(p.texture[2], 0.2, 1e-6);
  // The texture reaches the farthest boundary sample (the corners lie between samples).
  EXPECT_LE(p.texture_radius[0], std::hypot(1.0, 0.5) + 1e-6);
  EXPECT_GT(p.texture_radius[0], 1.07);
  const PlaneSet back = plane_set_from_params(set, p);
  validate_plane_set(back, "round trip");
  const PlaneSetErrors e = plane_set_errors(back, set);
  EXPECT_EQ(e.matched, 2);
  EXPECT_LT(e.normal_deg, 1e-3);
  EXPECT_LT(e.offset_m, 1e-6);
  EXPECT_GT(e.boundary_iou, 0.97);  // 64 samples of a rectangle and an octagon
  EXPECT_EQ(back.planes[0].color, (std::array<uint8_t, 3>{255, 0, 51}));
}

TEST(RefineModel, ProjectionKeepsTheFrameValid) {
  PlaneParams p = plane_params_from_set(two_planes(), {16, 4, 2}, "test");
  p.normals[0] += 0.3f;  // the wall's normal off unit length
  p.axes[4] += 0.5f;     // the floor's axis out of its plane
  p.centres[2] += 0.2f;  // the wall's centre off its plane (z is in-plane there: stays)
  p.centres[5] += 0.1f;  // the floor's centre 10 cm above it
  p.radii[3] = -1.0f;
  p.texture[0] = 1.5f;
  project_plane_params(p);
  for (int i = 0; i < 2; ++i) {
    const Vector3d n(p.normals[3 * i], p.normals[3 * i + 1], p.normals[3 * i + 2]);
    const Vector3d u(p.axes[3 * i], p.axes[3 * i + 1], p.axes[3 * i + 2]);
    const Vector3d c(p.centres[3 * i], p.centres[3 * i + 1], p.centres[3 * i + 2]);
    EXPECT_NEAR(n.norm(), 1.0, 1e-6);
    EXPECT_NEAR(u.norm(), 1.0, 1e-6);
    EXPECT_NEAR(n.dot(u), 0.0, 1e-6);
    EXPECT_NEAR(n.dot(c) + p.offsets[size_t(i)], 0.0, 1e-6);
  }
  EXPECT_FLOAT_EQ(p.radii[3], 0.01f);
  EXPECT_FLOAT_EQ(p.texture[0], 1.0f);
}

TEST(RefineModel, PerturbationHasTheAskedErrors) {
  const PlaneSet set = two_planes();
  const PlaneSet moved = perturb_planes(set, {5, 0.05, 0.2, 3});
  validate_plane_set(moved, "perturbed");
  const PlaneSetErrors e = plane_set_errors(moved, set);
  EXPECT_EQ(e.matched, 2);
  EXPECT_NEAR(e.normal_deg, 5.0, 1e-6);
  EXPECT_NEAR(e.offset_m, 0.05, 0.05 * std::sin(5.0 * std::numbers::pi / 180) + 1e-9);
  // A tilt of 5° barely changes the projected area; the shrink leaves 0.8² of it.
  EXPECT_NEAR(e.boundary_iou, 0.64, 0.02);
  // Every plane has the same errors, so the area-weighted means equal them.
  EXPECT_NEAR(e.normal_deg_area_weighted, 5.0, 1e-6);
  EXPECT_NEAR(e.offset_m_area_weighted, e.offset_m, 0.05 * std::sin(5.0 * std::numbers::pi / 180) + 1e-9);

  // With one plane moved twice as far, the area weights decide the mean: the wall (2 m²) against the
  // floor's octagon (0.71 m²).
  PlaneSet far = moved;
  far.planes[0].offset += 0.05;  // the wall: the normal points at the origin, so 5 cm more error
  const PlaneSetErrors f = plane_set_errors(far, set);
  const double wall = f.planes[0].offset_m, floor = f.planes[1].offset_m;
  const double aw = f.planes[0].true_area, af = f.planes[1].true_area;
  EXPECT_GT(std::abs(wall - floor), 0.02);
  EXPECT_NEAR(f.offset_m_area_weighted, (wall * aw + floor * af) / (aw + af), 1e-9);
}

TEST(RefineModel, TexturedExportBakesTheColourFunction) {
  const PlaneSet set = two_planes();
  PlaneParams p = plane_params_from_set(set, {32, 4, 3}, "test");
  // Floor texture: red on the angular half θ < π (texels t = 0, 1), blue elsewhere.
  const int64_t texels = 4 * 3;
  for (int64_t t = 0; t < 4; ++t)
    for (int64_t j = 0; j < 3; ++j) {
      float* c = &p.texture[size_t(3 * (texels + t * 3 + j))];
      c[0] = t < 2 ? 1.0f : 0.0f, c[1] = 0.0f, c[2] = t < 2 ? 0.0f : 1.0f;
    }
  EXPECT_NEAR(polar_texture_colour(p, 1, 0.0, 0.2).x(), 1.0, 1e-9);
  EXPECT_NEAR(polar_texture_colour(p, 1, 3 * std::numbers::pi / 2, 0.2).z(), 1.0, 1e-9);
  // Halfway between texel t = 1 (red) and t = 2 (blue): bilinear.
  EXPECT_NEAR(polar_texture_colour(p, 1, 3 * std::numbers::pi / 4, 0.2).x(), 0.5, 1e-9);
  const PlaneSet out = textured_plane_set(set, p, 64);
  validate_plane_set(out, "textured");
  for (const Plane& q : out.planes) {
    ASSERT_TRUE(q.texture.has_value());
    EXPECT_EQ(q.texture->uv.size(), q.vertices.size());
    EXPECT_EQ(q.faces.size(), 32u);
    EXPECT_EQ(std::max(q.texture->image.width, q.texture->image.height), 64);
  }
  // The floor's texel at the image centre row, right edge: θ ≈ 0 when u points along the image's u.
  const auto& img = out.planes[1].texture->image;
  size_t red = 0, blue = 0;
  for (size_t i = 0; i < img.rgb.size(); i += 3) red += img.rgb[i] > 200, blue += img.rgb[i + 2] > 200;
  EXPECT_GT(red, img.rgb.size() / 3 / 4);
  EXPECT_GT(blue, img.rgb.size() / 3 / 4);
}

TEST(RefineModel, BadShapesThrow) {
  EXPECT_THROW(plane_params_from_set(two_planes(), {2, 4, 2}, "test"), Error);
  EXPECT_THROW(plane_params_from_set(two_planes(), {16, 4, 1}, "test"), Error);
  EXPECT_THROW(plane_params_from_set(two_planes(), {16, 64, 32}, "test"), Error);
  EXPECT_THROW(plane_params_from_set(PlaneSet{}, {16, 4, 2}, "test"), Error);
}

}  // namespace
}  // namespace uniplane::host
