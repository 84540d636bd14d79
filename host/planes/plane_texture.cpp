#include "host/planes/plane_texture.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <string>

#include "engine/util/error.h"

namespace uniplane::host {

std::array<uint8_t, 3> median_color(const std::vector<std::array<uint8_t, 3>>& colors) {
  if (colors.empty()) throw Error("median colour of an empty list");
  std::array<uint8_t, 3> out{};
  std::vector<uint8_t> channel(colors.size());
  for (size_t k = 0; k < 3; ++k) {
    for (size_t i = 0; i < colors.size(); ++i) channel[i] = colors[i][k];
    std::nth_element(channel.begin(), channel.begin() + long(channel.size() / 2), channel.end());
    out[k] = channel[channel.size() / 2];
  }
  return out;
}

PlaneTexture plane_texture(const Plane& plane, const std::vector<std::array<uint8_t, 3>>& vertex_colors,
                           const PlaneTextureOptions& o) {
  const std::string name = "plane " + std::to_string(plane.id);
  if (vertex_colors.size() != plane.vertices.size())
    throw Error(name + ": " + std::to_string(vertex_colors.size()) + " vertex colours for " +
                std::to_string(plane.vertices.size()) + " vertices");
  if (plane.faces.empty()) throw Error(name + ": no triangles to texture");
  if (!(o.texel_size > 0) || o.max_size < 1 || o.padding < 0)
    throw Error(name + ": texture options must be positive (texel size, maximum size) and padding >= 0");
  // The plane's 2D frame: e1 ⟂ n built from the world axis least aligned with n, e2 = n × e1.
  const Eigen::Vector3d n = plane.normal.normalized();
  Eigen::Index axis = 0;
  n.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d e1 = n.cross(Eigen::Vector3d::Unit(axis)).normalized();
  const Eigen::Vector3d e2 = n.cross(e1);
  std::vector<Eigen::Vector2d> st(plane.vertices.size());
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (size_t i = 0; i < st.size(); ++i) {
    st[i] = {plane.vertices[i].dot(e1), plane.vertices[i].dot(e2)};
    lo = lo.cwiseMin(st[i]);
    hi = hi.cwiseMax(st[i]);
  }
  const Eigen::Vector2d extent = hi - lo;
  const double texel =
      std::max(o.texel_size, extent.maxCoeff() / double(std::max(1, o.max_size - 2 * o.padding - 1)));
  const int W = int(std::ceil(extent.x() / texel)) + 1 + 2 * o.padding;
  const int H = int(std::ceil(extent.y() / texel)) + 1 + 2 * o.padding;
  const Eigen::Vector2d origin = lo - Eigen::Vector2d::Constant(o.padding * texel);

  PlaneTexture tex;
  tex.image.width = W;
  tex.image.height = H;
  tex.image.rgb.assign(size_t(W) * size_t(H) * 3, 0);
  tex.uv.resize(st.size());
  // Texture coordinates: texel (x, y) spans [x, x + 1) × [y, y + 1) in units of `texel` from `origin`.
  std::vector<Eigen::Vector2d> px(st.size());
  for (size_t i = 0; i < st.size(); ++i) {
    px[i] = (st[i] - origin) / texel;
    tex.uv[i] = Eigen::Vector2f(float(px[i].x() / W), float(px[i].y() / H));
  }
  std::vector<uint8_t> covered(size_t(W) * size_t(H), 0);
  for (const auto& f : plane.faces) {
    const Eigen::Vector2d &a = px[size_t(f[0])], &b = px[size_t(f[1])], &c = px[size_t(f[2])];
    const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (std::abs(area) < 1e-12) continue;
    const int x0 = std::max(0, int(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(W - 1, int(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, int(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(H - 1, int(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d p(x + 0.5, y + 0.5);  // the texel's centre
        const double wa = ((b - p).x() * (c - p).y() - (b - p).y() * (c - p).x()) / area;
        const double wb = ((c - p).x() * (a - p).y() - (c - p).y() * (a - p).x()) / area;
        const double wc = 1.0 - wa - wb;
        constexpr double kEps = -1e-9;
        if (wa < kEps || wb < kEps || wc < kEps) continue;
        const size_t t = size_t(y) * size_t(W) + size_t(x);
        for (int k = 0; k < 3; ++k)
          tex.image.rgb[t * 3 + size_t(k)] =
              uint8_t(std::clamp(std::lround(wa * vertex_colors[size_t(f[0])][size_t(k)] +
                                             wb * vertex_colors[size_t(f[1])][size_t(k)] +
                                             wc * vertex_colors[size_t(f[2])][size_t(k)]),
                                 0L, 255L));
        covered[t] = 1;
      }
  }
  // Uncovered texels: the colour of the nearest covered one (breadth-first over 4-neighbours).
  std::deque<size_t> queue;
  for (size_t t = 0; t < covered.size(); ++t)
    if (covered[t]) queue.push_back(t);
  while (!queue.empty()) {
    const size_t t = queue.front();
    queue.pop_front();
    const int x = int(t % size_t(W)), y = int(t / size_t(W));
    const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
    for (int k = 0; k < 4; ++k) {
      if (nx[k] < 0 || ny[k] < 0 || nx[k] >= W || ny[k] >= H) continue;
      const size_t u = size_t(ny[k]) * size_t(W) + size_t(nx[k]);
      if (covered[u]) continue;
      covered[u] = 1;
      std::copy_n(&tex.image.rgb[t * 3], 3, &tex.image.rgb[u * 3]);
      queue.push_back(u);
    }
  }
  return tex;
}

}  // namespace uniplane::host
