#include "host/planes/polygon_triangulation.h"

#include <Eigen/Geometry>

#include <cmath>
#include <numeric>

#include "engine/util/error.h"

namespace uniplane::host {

namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

double signed_area(const std::vector<Eigen::Vector2d>& loop) {
  double a = 0.0;
  for (size_t i = 0; i < loop.size(); ++i) {
    const auto& p = loop[i];
    const auto& q = loop[(i + 1) % loop.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

// True if p lies inside or on triangle (a, b, c), which is counter-clockwise.
bool in_triangle(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                 const Eigen::Vector2d& c) {
  return cross2(a, b, p) >= 0.0 && cross2(b, c, p) >= 0.0 && cross2(c, a, p) >= 0.0;
}

}  // namespace

std::pair<Eigen::Vector3d, Eigen::Vector3d> plane_basis(const Eigen::Vector3d& normal) {
  const Eigen::Vector3d n = normal.normalized();
  // The world axis least aligned with n gives a well-conditioned first tangent.
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  if (std::abs(n.y()) < std::abs(n.x()) && std::abs(n.y()) <= std::abs(n.z()))
    axis = Eigen::Vector3d::UnitY();
  if (std::abs(n.z()) < std::abs(n.x()) && std::abs(n.z()) < std::abs(n.y())) axis = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d u = (axis - axis.dot(n) * n).normalized();
  return {u, n.cross(u)};
}

bool inside_polygon(const std::vector<Eigen::Vector2d>& loop, const Eigen::Vector2d& x) {
  bool in = false;
  for (size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
    const Eigen::Vector2d &a = loop[i], &b = loop[j];
    if ((a.y() > x.y()) != (b.y() > x.y()) &&
        x.x() < (b.x() - a.x()) * (x.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

std::vector<Eigen::Vector3i> triangulate_polygon(const std::vector<Eigen::Vector2d>& loop) {
  if (loop.size() < 3) throw Error("triangulate_polygon: a polygon needs at least 3 vertices");
  const double area = signed_area(loop);
  double extent = 0.0;
  for (const auto& p : loop) extent = std::max(extent, (p - loop[0]).norm());
  if (!(std::abs(area) > 1e-12 * std::max(1.0, extent * extent)))
    throw Error("triangulate_polygon: the polygon has zero area");
  std::vector<int> remaining(loop.size());
  std::iota(remaining.begin(), remaining.end(), 0);
  if (area < 0) std::reverse(remaining.begin(), remaining.end());  // work counter-clockwise

  std::vector<Eigen::Vector3i> triangles;
  size_t guard = 0;
  size_t i = 0;
  while (remaining.size() > 3) {
    const size_t n = remaining.size();
    const int a = remaining[(i + n - 1) % n], b = remaining[i % n], c = remaining[(i + 1) % n];
    bool ear = cross2(loop[a], loop[b], loop[c]) > 0.0;  // convex corner
    for (size_t k = 0; ear && k < n; ++k) {
      const int q = remaining[k];
      if (q == a || q == b || q == c) continue;
      if (loop[q] == loop[a] || loop[q] == loop[b] || loop[q] == loop[c]) continue;
      if (in_triangle(loop[q], loop[a], loop[b], loop[c])) ear = false;
    }
    if (ear) {
      triangles.emplace_back(a, b, c);
      remaining.erase(remaining.begin() + long(i % n));
      guard = 0;
      if (i >= remaining.size()) i = 0;
      continue;
    }
    // Collinear corners are dropped rather than clipped, so they never block progress.
    if (std::abs(cross2(loop[a], loop[b], loop[c])) <= 1e-15 * std::max(1.0, extent * extent)) {
      remaining.erase(remaining.begin() + long(i % n));
      guard = 0;
      if (i >= remaining.size()) i = 0;
      continue;
    }
    i = (i + 1) % n;
    if (++guard > n) throw Error("triangulate_polygon: no ear left (the polygon intersects itself)");
  }
  if (remaining.size() == 3 && cross2(loop[remaining[0]], loop[remaining[1]], loop[remaining[2]]) > 0.0)
    triangles.emplace_back(remaining[0], remaining[1], remaining[2]);
  return triangles;
}

void mesh_from_polygons(Plane& plane) {
  if (!plane.faces.empty() || plane.polygons.empty()) return;
  const auto [u, v] = plane_basis(plane.normal);
  for (const auto& poly : plane.polygons) {
    std::vector<Eigen::Vector2d> loop;
    for (const auto& p : poly) loop.emplace_back(u.dot(p), v.dot(p));
    std::vector<Eigen::Vector3i> tris;
    try {
      tris = triangulate_polygon(loop);
    } catch (const Error& e) {
      throw Error("plane " + std::to_string(plane.id) + ": " + e.what());
    }
    const int base = int(plane.vertices.size());
    for (const auto& p : poly)
      plane.vertices.push_back(p - (plane.normal.dot(p) + plane.offset) * plane.normal);
    for (const auto& t : tris) plane.faces.emplace_back(t + Eigen::Vector3i::Constant(base));
  }
}

void mesh_from_polygons(PlaneSet& set) {
  for (auto& p : set.planes) mesh_from_polygons(p);
}

}  // namespace uniplane::host
