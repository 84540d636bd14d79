#include "host/refine/plane_errors.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/nn/rng.h"
#include "host/planes/polygon_triangulation.h"

namespace uniplane::host {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

Vector3d vertex_mean(const Plane& p) {
  Vector3d m = Vector3d::Zero();
  size_t n = 0;
  for (const auto& l : p.polygons)
    for (const auto& x : l) m += x, ++n;
  return n ? Vector3d(m / double(n)) : m;
}

double boundary_iou(const Plane& pred, const Plane& gt) {
  const auto [u, v] = plane_basis(gt.normal);
  const auto project = [&](const Plane& p) {
    std::vector<std::vector<Vector2d>> loops;
    for (const auto& l : p.polygons) {
      loops.emplace_back();
      for (const auto& x : l) loops.back().emplace_back(x.dot(u), x.dot(v));
    }
    return loops;
  };
  const auto a = project(pred), b = project(gt);
  Vector2d lo(1e30, 1e30), hi(-1e30, -1e30);
  for (const auto* s : {&a, &b})
    for (const auto& l : *s)
      for (const auto& x : l) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const int n = 256;
  size_t inter = 0, uni = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Vector2d x(lo.x() + (i + 0.5) * (hi.x() - lo.x()) / n,
                       lo.y() + (j + 0.5) * (hi.y() - lo.y()) / n);
      const auto in = [&](const std::vector<std::vector<Vector2d>>& s) {
        return std::any_of(s.begin(), s.end(),
                           [&](const auto& l) { return l.size() >= 3 && inside_polygon(l, x); });
      };
      const bool ia = in(a), ib = in(b);
      inter += ia && ib;
      uni += ia || ib;
    }
  return uni ? double(inter) / double(uni) : 0.0;
}

}  // namespace

PlaneSetErrors plane_set_errors(const PlaneSet& pred, const PlaneSet& gt) {
  PlaneSetErrors e;
  double area = 0;
  for (const Plane& g : gt.planes) {
    const Plane* p = pred.find(g.id);
    if (!p || g.polygons.empty() || p->polygons.empty()) continue;
    const double c = std::clamp(p->normal.normalized().dot(g.normal.normalized()), -1.0, 1.0);
    Plane meshed = g;
    meshed.vertices.clear();
    meshed.faces.clear();
    mesh_from_polygons(meshed);
    PlaneError pe{g.id, std::acos(c) * 180.0 / std::numbers::pi,
                  std::abs(p->normal.normalized().dot(vertex_mean(g)) + p->offset), boundary_iou(*p, g),
                  meshed.area()};
    e.normal_deg += pe.normal_deg;
    e.offset_m += pe.offset_m;
    e.boundary_iou += pe.boundary_iou;
    e.boundary_iou_area_weighted += pe.boundary_iou * pe.true_area;
    e.normal_deg_area_weighted += pe.normal_deg * pe.true_area;
    e.offset_m_area_weighted += pe.offset_m * pe.true_area;
    area += pe.true_area;
    e.planes.push_back(pe);
    ++e.matched;
  }
  if (area > 0) {
    e.boundary_iou_area_weighted /= area;
    e.normal_deg_area_weighted /= area;
    e.offset_m_area_weighted /= area;
  }
  if (e.matched) {
    e.normal_deg /= e.matched;
    e.offset_m /= e.matched;
    e.boundary_iou /= e.matched;
  }
  return e;
}

PlaneSet perturb_planes(const PlaneSet& set, const PlanePerturbation& pp) {
  nn::Rng rng(pp.seed);
  PlaneSet out;
  for (const Plane& src : set.planes) {
    Plane p = src;
    if (p.polygons.empty()) {
      out.planes.push_back(p);
      continue;
    }
    const Vector3d m = vertex_mean(p);
    const auto [u, v] = plane_basis(p.normal);
    const double phi = rng.uniform(0.0, 2 * std::numbers::pi);
    const Vector3d axis = std::cos(phi) * u + std::sin(phi) * v;
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(pp.normal_deg * std::numbers::pi / 180.0, axis).toRotationMatrix();
    const double shift = rng.uniform(0.0, 1.0) < 0.5 ? -pp.offset_m : pp.offset_m;
    p.normal = (R * p.normal).normalized();
    for (auto& l : p.polygons)
      for (auto& x : l) x = m + shift * p.normal + (1.0 - pp.shrink) * (R * (x - m));
    p.offset = -p.normal.dot(m + shift * p.normal);
    p.vertices.clear();
    p.faces.clear();
    p.texture.reset();
    mesh_from_polygons(p);
    out.planes.push_back(std::move(p));
  }
  return out;
}

}  // namespace uniplane::host
