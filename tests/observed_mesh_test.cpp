// ObservedVertices: a wall seen through a camera whose left half is hidden by a box in front of it, with
// the depth map written analytically, keeps exactly the wall's visible triangles.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/util/error.h"
#include "host/synth/observed_mesh.h"
#include "host/synth/synth_ground_truth.h"

namespace uniplane::host::synth {
namespace {

// A 4 x 2 m wall on the plane y = 3 (normal -y, facing the camera at the origin looking along +y),
// x in [-2, 2], z in [-1, 1], as one quad subdivided to 0.1 m edges.
Plane wall() {
  Plane p;
  p.id = 7;
  p.normal = Eigen::Vector3d(0, -1, 0);
  p.offset = 3;
  p.vertices = {{-2, 3, -1}, {2, 3, -1}, {2, 3, 1}, {-2, 3, 1}};
  p.faces = {{0, 1, 2}, {0, 2, 3}};
  subdivide_mesh(p, 0.1);
  return p;
}

// Camera at the origin looking along +y (OpenCV axes: x right = +x, y down = -z, z forward = +y).
Eigen::Matrix4d camera() {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return m;
}

TEST(ObservedMesh, OccludedAndOutOfViewPartsAreDropped) {
  PlaneSet set;
  set.planes.push_back(wall());
  const int w = 161, h = 121;
  Eigen::Matrix3d K;
  K << 40, 0, 80, 0, 40, 60, 0, 0, 1;  // 2 m at depth 3 spans 27 px: the wall's middle 4 x 2 m fits in view
  // Depth: the wall at 3 m, except pixels left of the image centre column 80 - 13 = 67, where a box at
  // 1.5 m hides it (x < -1 on the wall projects left of column 80 - 40/3 ≈ 66.7).
  std::vector<float> depth(size_t(w) * h, 3.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (x < 67) depth[size_t(y) * w + x] = 1.5f;
  ObservedVertices observed(set);
  EXPECT_EQ(observed.observed_fraction(), 0.0);
  observed.observe(camera(), K, w, h, depth);
  const PlaneSet part = observed.observed_part();
  ASSERT_EQ(part.planes.size(), 1u);
  const Plane& p = part.planes[0];
  EXPECT_EQ(p.id, 7);
  EXPECT_FALSE(p.faces.empty());
  double min_x = 1e9, max_x = -1e9;
  for (const auto& v : p.vertices) {
    min_x = std::min(min_x, v.x());
    max_x = std::max(max_x, v.x());
  }
  // Hidden left of x = -1 (up to a vertex spacing and the 3x3 block), all seen to the right edge.
  EXPECT_NEAR(min_x, -1.0, 0.21);
  EXPECT_DOUBLE_EQ(max_x, 2.0);
  for (const auto& f : p.faces)
    for (int k = 0; k < 3; ++k) ASSERT_LT(size_t(f[k]), p.vertices.size());
  const double fraction = observed.observed_fraction();
  EXPECT_GT(fraction, 0.7);
  EXPECT_LT(fraction, 0.8);

  // A second frame from behind the wall sees nothing (the wall is behind that camera's near plane).
  Eigen::Matrix4d back = camera();
  back.topRightCorner<3, 1>() = Eigen::Vector3d(0, 10, 0);
  observed.observe(back, K, w, h, depth);
  EXPECT_DOUBLE_EQ(observed.observed_fraction(), fraction);

  // The whole wall, unoccluded, from farther back: every vertex seen.
  Eigen::Matrix4d far = camera();
  far.topRightCorner<3, 1>() = Eigen::Vector3d(0, -3, 0);
  std::vector<float> far_depth(size_t(w) * h, 6.0f);
  observed.observe(far, K, w, h, far_depth);
  EXPECT_DOUBLE_EQ(observed.observed_fraction(), 1.0);
  EXPECT_EQ(observed.observed_part().planes[0].faces.size(), set.planes[0].faces.size());
}

TEST(ObservedMesh, NothingSeenLeavesNoPlaneAndBadDepthIsAnError) {
  PlaneSet set;
  set.planes.push_back(wall());
  ObservedVertices observed(set);
  Eigen::Matrix3d K;
  K << 40, 0, 20, 0, 40, 15, 0, 0, 1;
  std::vector<float> empty(41 * 31, 0.0f);
  observed.observe(camera(), K, 41, 31, empty);
  EXPECT_TRUE(observed.observed_part().planes.empty());
  EXPECT_THROW(observed.observe(camera(), K, 41, 30, empty), Error);
}

}  // namespace
}  // namespace uniplane::host::synth
