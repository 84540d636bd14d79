#include "host/synth/plane_builder.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "engine/util/error.h"

namespace uniplane::host::synth {

std::vector<Eigen::Vector2d> rect_loop(const Rect2& r) {
  return {{r.a0, r.b0}, {r.a1, r.b0}, {r.a1, r.b1}, {r.a0, r.b1}};
}

std::vector<Rect2> subtract_rects(const Rect2& outer, const std::vector<Rect2>& holes) {
  std::vector<double> xs{outer.a0, outer.a1};
  for (const auto& h : holes) {
    xs.push_back(std::clamp(h.a0, outer.a0, outer.a1));
    xs.push_back(std::clamp(h.a1, outer.a0, outer.a1));
  }
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  std::vector<Rect2> out;
  std::vector<std::pair<double, double>> previous;  // the last slab's y intervals, for merging
  for (size_t i = 0; i + 1 < xs.size(); ++i) {
    const double x0 = xs[i], x1 = xs[i + 1], xm = 0.5 * (x0 + x1);
    // y ranges of holes covering this slab, then the gaps between them.
    std::vector<std::pair<double, double>> cut;
    for (const auto& h : holes)
      if (h.a0 <= xm && xm <= h.a1) cut.push_back({std::max(h.b0, outer.b0), std::min(h.b1, outer.b1)});
    std::sort(cut.begin(), cut.end());
    std::vector<std::pair<double, double>> keep;
    double y = outer.b0;
    for (const auto& [c0, c1] : cut) {
      if (c0 > y) keep.push_back({y, c0});
      y = std::max(y, c1);
    }
    if (y < outer.b1) keep.push_back({y, outer.b1});
    if (keep == previous && !out.empty()) {
      // Same intervals as the slab to the left: widen its rectangles instead of adding new ones.
      for (size_t k = 0; k < keep.size(); ++k) out[out.size() - keep.size() + k].a1 = x1;
    } else {
      for (const auto& [y0, y1] : keep) out.push_back({x0, y0, x1, y1});
    }
    previous = keep;
  }
  return out;
}

SynthPlane plane_from_frame(PlaneKind kind, std::string label, const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  SynthPlane p;
  p.kind = kind;
  p.label = std::move(label);
  p.origin = origin;
  p.u_axis = u;
  p.v_axis = v;
  p.normal = u.cross(v).normalized();
  p.offset = -p.normal.dot(origin);
  return p;
}

SynthPlane rect_plane(PlaneKind kind, std::string label, const Eigen::Vector3d& corner,
                      const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, const Eigen::Vector3d& facing) {
  // Flip e2 (not swap the edges) so that u stays along e1: a vertical rectangle then gets v pointing
  // down and textures stand upright.
  Eigen::Vector3d origin = corner, a = e1, b = e2;
  if (a.cross(b).dot(facing) < 0) {
    origin += b;
    b = -b;
  }
  if (b.z() > 1e-9 && std::abs(a.cross(b).normalized().z()) < 0.9) {  // upright surface with v going up
    origin += a + b;
    a = -a;
    b = -b;
  }
  SynthPlane p = plane_from_frame(kind, std::move(label), origin, a.normalized(), b.normalized());
  p.pieces.push_back(rect_loop({0, 0, a.norm(), b.norm()}));
  return p;
}

SynthPlane polygon_plane(PlaneKind kind, std::string label, const std::vector<Eigen::Vector3d>& loop,
                         const Eigen::Vector3d& facing) {
  if (loop.size() < 3 || loop.size() > size_t(kMaxPieceEdges))
    throw Error("synth: polygon_plane '" + label + "' needs 3.." + std::to_string(kMaxPieceEdges) +
                " points");
  Eigen::Vector3d newell = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < loop.size(); ++i) newell += loop[i].cross(loop[(i + 1) % loop.size()]);
  Eigen::Vector3d n = newell.normalized();
  std::vector<Eigen::Vector3d> pts = loop;
  if (n.dot(facing) < 0) {
    std::reverse(pts.begin(), pts.end());
    n = -n;
  }
  const Eigen::Vector3d u = (pts[1] - pts[0]).normalized();
  const Eigen::Vector3d v = n.cross(u);
  SynthPlane p = plane_from_frame(kind, std::move(label), pts[0], u, v);
  std::vector<Eigen::Vector2d> piece;
  for (const auto& q : pts) piece.push_back({(q - pts[0]).dot(u), (q - pts[0]).dot(v)});
  p.pieces.push_back(std::move(piece));
  return p;
}

std::vector<SynthPlane> box_planes(const BoxSpec& box, PlaneKind kind, const std::string& name) {
  const Eigen::Vector3d ax(std::cos(box.yaw), std::sin(box.yaw), 0);
  const Eigen::Vector3d ay(-std::sin(box.yaw), std::cos(box.yaw), 0);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d c(box.centre.x(), box.centre.y(), box.z0);
  const double hx = box.half.x(), hy = box.half.y(), h = box.z1 - box.z0;
  std::vector<SynthPlane> out;
  auto side = [&](bool skip, const Eigen::Vector3d& n, const Eigen::Vector3d& along, double half_along,
                  double half_out, const char* what) {
    if (skip) return;
    const Eigen::Vector3d corner = c + half_out * n - half_along * along;
    out.push_back(rect_plane(kind, name + " side " + what, corner, 2 * half_along * along, h * z, n));
  };
  side(box.skip_px, ax, ay, hy, hx, "+x");
  side(box.skip_nx, -ax, ay, hy, hx, "-x");
  side(box.skip_py, ay, ax, hx, hy, "+y");
  side(box.skip_ny, -ay, ax, hx, hy, "-y");
  const Eigen::Vector3d corner_low = c - hx * ax - hy * ay;
  if (!box.skip_top)
    out.push_back(rect_plane(kind, name + " top", corner_low + h * z, 2 * hx * ax, 2 * hy * ay, z));
  if (!box.skip_bottom)
    out.push_back(rect_plane(kind, name + " bottom", corner_low, 2 * hx * ax, 2 * hy * ay, -z));
  return out;
}

Obstacle box_obstacle(const BoxSpec& box) {
  return Obstacle{box.centre, box.half, box.yaw, box.z1};
}

}  // namespace uniplane::host::synth
