#include "host/planes/plane_boundary.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "host/planes/polygon_triangulation.h"

namespace uniplane::host {
namespace {

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

}  // namespace

std::vector<Eigen::Vector3d> convex_boundary(const Eigen::Vector3d& normal, double offset,
                                             const std::vector<Eigen::Vector3d>& points, double min_area_m2) {
  const auto [u, v] = plane_basis(normal);  // u × v = n: counter-clockwise in (u, v) is as seen from n
  std::vector<Eigen::Vector2d> p;
  p.reserve(points.size());
  for (const auto& x : points) p.emplace_back(x.dot(u), x.dot(v));
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return {};
  // Andrew's monotone chain; `<= 0` pops collinear points.
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k - 1);
  double area2 = 0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % hull.size()];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  if (hull.size() < 3 || 0.5 * area2 <= min_area_m2) return {};
  const Eigen::Vector3d origin = -offset * normal;
  std::vector<Eigen::Vector3d> loop;
  loop.reserve(hull.size());
  for (const auto& h : hull) loop.push_back(origin + h.x() * u + h.y() * v);
  return loop;
}

}  // namespace uniplane::host

namespace uniplane::host {
namespace {

// A raster of cells with a border of empty cells, row-major (x along u, y along v).
struct Raster {
  int w = 0, h = 0;
  std::vector<uint8_t> on;
  bool at(int x, int y) const {
    return x >= 0 && y >= 0 && x < w && y < h && on[size_t(y) * size_t(w) + size_t(x)];
  }
  uint8_t& cell(int x, int y) { return on[size_t(y) * size_t(w) + size_t(x)]; }
};

Raster morph(const Raster& r, bool dilate) {
  Raster o = r;
  for (int y = 0; y < r.h; ++y)
    for (int x = 0; x < r.w; ++x) {
      bool any = false, all = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const bool v = r.at(x + dx, y + dy);
          any = any || v;
          all = all && v;
        }
      o.cell(x, y) = dilate ? any : all;
    }
  return o;
}

// Cells 4-connected to the seeds' value class, by flood fill from `seeds`.
std::vector<int> flood(const Raster& r, bool value, const std::vector<std::pair<int, int>>& seeds) {
  std::vector<int> label(r.on.size(), 0);
  std::vector<std::pair<int, int>> stack;
  for (const auto& s : seeds)
    if (r.at(s.first, s.second) == value && !label[size_t(s.second) * size_t(r.w) + size_t(s.first)]) {
      label[size_t(s.second) * size_t(r.w) + size_t(s.first)] = 1;
      stack.push_back(s);
    }
  while (!stack.empty()) {
    const auto [x, y] = stack.back();
    stack.pop_back();
    const int nx[4] = {x + 1, x - 1, x, x}, ny[4] = {y, y, y + 1, y - 1};
    for (int k = 0; k < 4; ++k) {
      if (nx[k] < 0 || ny[k] < 0 || nx[k] >= r.w || ny[k] >= r.h || r.at(nx[k], ny[k]) != value) continue;
      int& l = label[size_t(ny[k]) * size_t(r.w) + size_t(nx[k])];
      if (!l) {
        l = 1;
        stack.emplace_back(nx[k], ny[k]);
      }
    }
  }
  return label;
}

void keep_largest_component(Raster& r) {
  std::vector<int> comp(r.on.size(), -1);
  int best = -1;
  size_t best_size = 0;
  for (int y = 0, id = 0; y < r.h; ++y)
    for (int x = 0; x < r.w; ++x) {
      if (!r.at(x, y) || comp[size_t(y) * size_t(r.w) + size_t(x)] >= 0) continue;
      const std::vector<int> l = flood(r, true, {{x, y}});
      size_t n = 0;
      for (size_t i = 0; i < l.size(); ++i)
        if (l[i]) {
          comp[i] = id;
          ++n;
        }
      if (n > best_size) {
        best_size = n;
        best = id;
      }
      ++id;
    }
  for (size_t i = 0; i < r.on.size(); ++i) r.on[i] = comp[i] == best;
}

// Fills holes and diagonal pinches until neither is left; returns when stable.
void make_simple(Raster& r) {
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<std::pair<int, int>> border;
    for (int x = 0; x < r.w; ++x) border.insert(border.end(), {{x, 0}, {x, r.h - 1}});
    for (int y = 0; y < r.h; ++y) border.insert(border.end(), {{0, y}, {r.w - 1, y}});
    const std::vector<int> outside = flood(r, false, border);
    for (size_t i = 0; i < r.on.size(); ++i)
      if (!r.on[i] && !outside[i]) r.on[i] = 1;
    for (int y = 0; y + 1 < r.h; ++y)
      for (int x = 0; x + 1 < r.w; ++x) {
        const bool a = r.at(x, y), b = r.at(x + 1, y), c = r.at(x, y + 1), d = r.at(x + 1, y + 1);
        if (a && d && !b && !c) {
          r.cell(x + 1, y) = 1;
          changed = true;
        } else if (b && c && !a && !d) {
          r.cell(x, y) = 1;
          changed = true;
        }
      }
  }
}

}  // namespace

std::vector<Eigen::Vector3d> outline_boundary(const Eigen::Vector3d& normal, double offset,
                                              const std::vector<Eigen::Vector3d>& points, double cell_m) {
  if (points.empty() || !(cell_m > 0)) return {};
  const auto [u, v] = plane_basis(normal);
  std::vector<Eigen::Vector2i> idx;
  idx.reserve(points.size());
  Eigen::Vector2i lo(INT32_MAX, INT32_MAX), hi(INT32_MIN, INT32_MIN);
  for (const auto& x : points) {
    const Eigen::Vector2i c(int(std::lround(x.dot(u) / cell_m)), int(std::lround(x.dot(v) / cell_m)));
    idx.push_back(c);
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  constexpr int kMargin = 2;  // empty border: room for the closing and the outside flood
  Raster r;
  r.w = hi.x() - lo.x() + 1 + 2 * kMargin;
  r.h = hi.y() - lo.y() + 1 + 2 * kMargin;
  r.on.assign(size_t(r.w) * size_t(r.h), 0);
  for (const auto& c : idx) r.cell(c.x() - lo.x() + kMargin, c.y() - lo.y() + kMargin) = 1;
  r = morph(morph(r, true), false);
  keep_largest_component(r);
  make_simple(r);

  // Directed boundary edges, counter-clockwise around the filled cells, between corner points; corner
  // (x, y) is the lower-left corner of cell (x, y). Without holes or pinches each corner has one out-edge.
  std::vector<int> next(size_t(r.w + 1) * size_t(r.h + 1), -1);
  auto corner = [&](int x, int y) { return y * (r.w + 1) + x; };
  size_t edges = 0;
  int start = -1;
  for (int y = 0; y < r.h; ++y)
    for (int x = 0; x < r.w; ++x) {
      if (!r.at(x, y)) continue;
      const std::pair<int, int> e[4][2] = {{{x, y}, {x + 1, y}},
                                           {{x + 1, y}, {x + 1, y + 1}},
                                           {{x + 1, y + 1}, {x, y + 1}},
                                           {{x, y + 1}, {x, y}}};
      const bool open[4] = {!r.at(x, y - 1), !r.at(x + 1, y), !r.at(x, y + 1), !r.at(x - 1, y)};
      for (int k = 0; k < 4; ++k)
        if (open[k]) {
          const int from = corner(e[k][0].first, e[k][0].second);
          next[size_t(from)] = corner(e[k][1].first, e[k][1].second);
          if (start < 0) start = from;
          ++edges;
        }
    }
  if (start < 0) return {};
  std::vector<Eigen::Vector2i> loop;
  for (int c = start; loop.size() <= edges;) {
    loop.emplace_back(c % (r.w + 1), c / (r.w + 1));
    c = next[size_t(c)];
    if (c == start || c < 0) break;
  }
  if (loop.size() != edges) return convex_boundary(normal, offset, points);  // not one simple loop
  // Drop corners where the direction does not change.
  std::vector<Eigen::Vector2i> simple;
  for (size_t i = 0; i < loop.size(); ++i) {
    const Eigen::Vector2i a = loop[(i + loop.size() - 1) % loop.size()], b = loop[i],
                          c = loop[(i + 1) % loop.size()];
    const Eigen::Vector2i d1 = b - a, d2 = c - b;
    if (d1.x() * d2.y() - d1.y() * d2.x() != 0) simple.push_back(b);
  }
  const Eigen::Vector3d origin = -offset * normal;
  std::vector<Eigen::Vector3d> out;
  out.reserve(simple.size());
  for (const auto& p : simple) {
    // Corner (x, y) in raster units is at cell index (x + lo − margin − ½).
    const double a = (double(p.x() + lo.x() - kMargin) - 0.5) * cell_m;
    const double b = (double(p.y() + lo.y() - kMargin) - 0.5) * cell_m;
    out.push_back(origin + a * u + b * v);
  }
  return out;
}

}  // namespace uniplane::host
