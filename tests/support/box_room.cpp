#include "tests/support/box_room.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace uniplane::test {

double SceneRect::area() const {
  const Eigen::Vector3d e = hi - lo;
  double a = 1;
  for (int k = 0; k < 3; ++k)
    if (std::abs(normal[k]) < 0.5) a *= e[k];
  return a;
}

Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(z.dot(up)) > 0.99) up = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = z.cross(up).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 1>(0, 0) = x;
  T.block<3, 1>(0, 1) = y;
  T.block<3, 1>(0, 2) = z;
  T.block<3, 1>(0, 3) = eye;
  return T;
}

namespace {

// Ray-box slab test: entry distance of o + t d into the solid box, or +inf.
double ray_enter_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const SolidBox& b) {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (o[k] < b.lo[k] || o[k] > b.hi[k]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double a = (b.lo[k] - o[k]) / d[k], c = (b.hi[k] - o[k]) / d[k];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
}

// Exit distance of o + t d from the room's inside.
double ray_exit_room(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& size) {
  double t = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 1e-15) t = std::min(t, (size[k] - o[k]) / d[k]);
    if (d[k] < -1e-15) t = std::min(t, -o[k] / d[k]);
  }
  return t;
}

double distance_to_box(const Eigen::Vector3d& p, const SolidBox& b) {
  // Outside: Euclidean distance to the box; inside: distance to the nearest face.
  const Eigen::Vector3d q = (p - b.lo).cwiseMin(b.hi - p);  // > 0 inside along each axis
  if ((q.array() >= 0).all()) return q.minCoeff();
  const Eigen::Vector3d outside = (b.lo - p).cwiseMax(p - b.hi).cwiseMax(0.0);
  return outside.norm();
}

// Ray parameter of each pixel's first hit along R (u, v, 1) (so it is the depth z), +inf for none;
// `hit` gets (pixel index, t) per pixel.
template <typename Hit>
void cast_rays(const BoxRoom& room, const Eigen::Matrix3d& K, const Eigen::Matrix4d& c2w, int width,
               int height, Hit&& hit) {
  const Eigen::Matrix3d R = c2w.block<3, 3>(0, 0);
  const Eigen::Vector3d o = c2w.block<3, 1>(0, 3);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3d dc((u - K(0, 2)) / K(0, 0), (v - K(1, 2)) / K(1, 1), 1.0);  // z = 1
      const Eigen::Vector3d d = R * dc;
      double t = ray_exit_room(o, d, room.size);
      for (const SolidBox& b : room.solids) t = std::min(t, ray_enter_box(o, d, b));
      hit(size_t(v) * size_t(width) + size_t(u), o + t * d, t);
    }
}

}  // namespace

std::vector<float> render_depth(const BoxRoom& room, const Eigen::Matrix3d& K, const Eigen::Matrix4d& c2w,
                                int width, int height) {
  std::vector<float> depth(size_t(width) * size_t(height), 0.0f);
  cast_rays(room, K, c2w, width, height, [&](size_t i, const Eigen::Vector3d&, double t) {
    if (std::isfinite(t)) depth[i] = float(t);
  });
  return depth;
}

std::vector<int> render_face_ids(const BoxRoom& room, const Eigen::Matrix3d& K, const Eigen::Matrix4d& c2w,
                                 int width, int height) {
  const std::vector<SceneRect> rects = scene_rects(room);
  std::vector<int> ids(size_t(width) * size_t(height), -1);
  cast_rays(room, K, c2w, width, height, [&](size_t i, const Eigen::Vector3d& p, double t) {
    if (!std::isfinite(t)) return;
    double best = 1e-6;  // the hit lies on its face up to rounding
    for (size_t r = 0; r < rects.size(); ++r) {
      const SceneRect& q = rects[r];
      const double off = std::abs(q.normal.dot(p) + q.offset);
      if (off < best && ((p - q.lo).array() > -1e-6).all() && ((q.hi - p).array() > -1e-6).all()) {
        best = off;
        ids[i] = int(r);
      }
    }
  });
  return ids;
}

double distance_to_surface(const BoxRoom& room, const Eigen::Vector3d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) d = std::min({d, std::abs(p[k]), std::abs(room.size[k] - p[k])});
  for (const SolidBox& b : room.solids) d = std::min(d, distance_to_box(p, b));
  return d;
}

std::vector<SceneRect> scene_rects(const BoxRoom& room) {
  std::vector<SceneRect> out;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    n[k] = 1;  // the wall at 0 faces +k
    Eigen::Vector3d hi = room.size;
    hi[k] = 0;
    out.push_back({n, 0.0, zero, hi});
    Eigen::Vector3d lo = zero;
    lo[k] = room.size[k];
    out.push_back({-n, room.size[k], lo, room.size});
  }
  for (const SolidBox& b : room.solids)
    for (int k = 0; k < 3; ++k)
      for (int s = 0; s < 2; ++s) {
        const double c = s ? b.hi[k] : b.lo[k];
        if (c <= 1e-12 || c >= room.size[k] - 1e-12) continue;  // against a wall or the floor
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        n[k] = s ? 1 : -1;
        Eigen::Vector3d lo = b.lo, hi = b.hi;
        lo[k] = hi[k] = c;
        out.push_back({n, -n[k] * c, lo, hi});
      }
  return out;
}

ops::TsdfView tsdf_view(const Eigen::Matrix3d& K, const Eigen::Matrix4d& c2w) {
  ops::TsdfView v;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v.K[size_t(r * 3 + c)] = K(r, c);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) v.camera_to_world[size_t(r * 4 + c)] = c2w(r, c);
  return v;
}

}  // namespace uniplane::test
