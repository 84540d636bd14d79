// Plane colour and texture from vertex colours (host/planes/plane_texture.h): on a tilted square with a
// colour gradient, every texel a triangle covers is the barycentric blend at its point (within the
// gradient across one texel), uncovered texels are filled, the size follows the texel size and the cap,
// and bad input is refused.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>

#include "engine/util/error.h"
#include "host/planes/plane_texture.h"

namespace uniplane {
namespace {

using Eigen::Vector3d;

// A side x side square on a tilted plane through `centre`, two triangles, corner colours below.
host::Plane tilted_square(double side, const Vector3d& centre) {
  host::Plane p;
  p.id = 3;
  p.normal = Vector3d(0.3, -0.5, 0.81).normalized();
  p.offset = -p.normal.dot(centre);
  const Vector3d a = p.normal.cross(Vector3d(0.2, 0.9, 0.1)).normalized(), b = p.normal.cross(a);
  for (int c = 0; c < 4; ++c) {
    const double s = (c == 1 || c == 2) ? 0.5 : -0.5, t = c >= 2 ? 0.5 : -0.5;
    p.vertices.push_back(centre + side * (s * a + t * b));
  }
  p.faces = {{0, 1, 2}, {0, 2, 3}};
  return p;
}

const std::vector<std::array<uint8_t, 3>> kCorner{
    {220, 30, 40}, {30, 200, 60}, {40, 50, 230}, {200, 210, 20}};

TEST(PlaneTexture, TexelsAreTheBlendOfTheVertexColours) {
  const host::Plane p = tilted_square(0.83, Vector3d(1.2, -0.4, 0.9));
  host::PlaneTextureOptions o;
  o.texel_size = 0.01;
  const host::PlaneTexture t = host::plane_texture(p, kCorner, o);
  // The square's extent in its own frame is at most its diagonal; padding 2 on each side.
  EXPECT_GE(t.image.width, 83 + 1 + 2 * o.padding);
  EXPECT_LE(t.image.width, int(std::ceil(0.83 * std::sqrt(2) / 0.01)) + 1 + 2 * o.padding);
  ASSERT_EQ(t.image.rgb.size(), size_t(t.image.width) * size_t(t.image.height) * 3);
  ASSERT_EQ(t.uv.size(), p.vertices.size());
  // Random points in each triangle: the texel at their UV holds their barycentric colour, up to the
  // gradient over one texel's diagonal (≤ 190 levels over 0.83 m: ~3.3 levels) and rounding.
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0, 1);
  double worst = 0;
  for (int n = 0; n < 2000; ++n) {
    const auto& f = p.faces[size_t(n % 2)];
    double wa = u(rng), wb = u(rng);
    if (wa + wb > 1) wa = 1 - wa, wb = 1 - wb;
    const double w[3] = {wa, wb, 1 - wa - wb};
    Eigen::Vector2f uv = Eigen::Vector2f::Zero();
    double want[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      uv += float(w[k]) * t.uv[size_t(f[k])];
      for (int c = 0; c < 3; ++c) want[c] += w[k] * kCorner[size_t(f[k])][size_t(c)];
    }
    const int x = int(std::floor(uv.x() * float(t.image.width))),
              y = int(std::floor(uv.y() * float(t.image.height)));
    ASSERT_TRUE(x >= 0 && y >= 0 && x < t.image.width && y < t.image.height);
    for (int c = 0; c < 3; ++c)
      worst = std::max(
          worst,
          std::abs(double(t.image.rgb[(size_t(y) * size_t(t.image.width) + size_t(x)) * 3 + size_t(c)]) -
                   want[c]));
  }
  EXPECT_LT(worst, 5.0);
  // Texels outside the square (the corners of its bounding box, the padding) are filled, not black.
  size_t black = 0;
  for (size_t i = 0; i < t.image.rgb.size(); i += 3)
    black += t.image.rgb[i] == 0 && t.image.rgb[i + 1] == 0 && t.image.rgb[i + 2] == 0;
  EXPECT_EQ(black, 0u);
  // Per channel: {30, 40, 200, 220}, {30, 50, 200, 210}, {20, 40, 60, 230}: the upper median.
  EXPECT_EQ(host::median_color(kCorner), (std::array<uint8_t, 3>{200, 200, 60}));
  EXPECT_EQ(host::median_color({kCorner[0], kCorner[1], kCorner[1]}), kCorner[1]);
}

TEST(PlaneTexture, LargePlanesAreCappedAndBadInputRefused) {
  const host::Plane big = tilted_square(37.0, Vector3d(0, 0, 0));
  host::PlaneTextureOptions o;
  o.max_size = 301;
  const host::PlaneTexture t = host::plane_texture(big, kCorner, o);
  EXPECT_LE(std::max(t.image.width, t.image.height), 301);
  EXPECT_GE(std::max(t.image.width, t.image.height), 290);
  for (const auto& uv : t.uv) EXPECT_TRUE(uv.x() > 0 && uv.x() < 1 && uv.y() > 0 && uv.y() < 1);
  EXPECT_THROW(host::plane_texture(big, {kCorner[0]}, o), Error);  // one colour for four vertices
  host::Plane empty = big;
  empty.faces.clear();
  EXPECT_THROW(host::plane_texture(empty, kCorner, o), Error);
  o.texel_size = 0;
  EXPECT_THROW(host::plane_texture(big, kCorner, o), Error);
  EXPECT_THROW(host::median_color({}), Error);
}

}  // namespace
}  // namespace uniplane
