#include "host/planes/plane_boundary.h"

#include <algorithm>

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
