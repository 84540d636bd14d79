#include "host/gt/plane_overlay.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "engine/util/error.h"
#include "host/planes/polygon_triangulation.h"
#include "host/util/atomic_file.h"

namespace uniplane::host {

namespace {

// One plane in camera coordinates: n·X + d = 0, and its loops in 2D plane coordinates (origin o, axes u, v).
struct CameraPlane {
  int id = -1;
  Eigen::Vector3d n, o, u, v;
  double d = 0;
  std::vector<std::vector<Eigen::Vector2d>> loops;
  Eigen::Vector2d lo, hi;  // bounds of the loops
};

CameraPlane camera_plane(const Plane& p, const Eigen::Matrix3d& R_cw, const Eigen::Vector3d& t_cw) {
  CameraPlane c;
  c.id = p.id;
  c.n = R_cw * p.normal;
  c.o = R_cw * (-p.offset * p.normal) + t_cw;  // the plane's point nearest the world origin
  c.d = -c.n.dot(c.o);
  c.u = c.n.unitOrthogonal();
  c.v = c.n.cross(c.u);
  std::vector<std::vector<Eigen::Vector3d>> loops = p.polygons;
  if (loops.empty())
    for (const Eigen::Vector3i& f : p.faces)
      loops.push_back({p.vertices[size_t(f[0])], p.vertices[size_t(f[1])], p.vertices[size_t(f[2])]});
  c.lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  c.hi = -c.lo;
  for (const auto& loop : loops) {
    if (loop.size() < 3) continue;
    std::vector<Eigen::Vector2d> l2;
    for (const Eigen::Vector3d& x : loop) {
      const Eigen::Vector3d xc = R_cw * x + t_cw - c.o;
      l2.emplace_back(xc.dot(c.u), xc.dot(c.v));
      c.lo = c.lo.cwiseMin(l2.back());
      c.hi = c.hi.cwiseMax(l2.back());
    }
    c.loops.push_back(std::move(l2));
  }
  return c;
}

}  // namespace

PlaneOverlay overlay_planes(const cv::Mat& rgb, const PlaneSet& set, const Eigen::Matrix3d& K,
                            const Eigen::Matrix4d& camera_to_world, const PlaneOverlayOptions& o) {
  if (rgb.empty() || rgb.type() != CV_8UC3) throw Error("overlay_planes: the photo must be non-empty RGB8");
  const Eigen::Matrix4d world_to_camera = camera_to_world.inverse();
  const Eigen::Matrix3d R = world_to_camera.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = world_to_camera.topRightCorner<3, 1>();
  std::vector<CameraPlane> planes;
  for (const Plane& p : set.planes) {
    CameraPlane c = camera_plane(p, R, t);
    if (!c.loops.empty()) planes.push_back(std::move(c));
  }
  const Eigen::Matrix3d K_inv = K.inverse();
  const int w = rgb.cols, h = rgb.rows;
  std::vector<int> ids(size_t(w) * size_t(h), -1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Eigen::Vector3d ray = K_inv * Eigen::Vector3d(x + 0.5, y + 0.5, 1.0);
      double nearest = std::numeric_limits<double>::infinity();
      for (const CameraPlane& c : planes) {
        const double den = c.n.dot(ray);
        if (std::abs(den) < 1e-12) continue;
        const double s = -c.d / den;  // the hit is s · ray
        if (!(s > 1e-6) || s >= nearest) continue;
        const Eigen::Vector3d q = s * ray - c.o;
        const Eigen::Vector2d p2(q.dot(c.u), q.dot(c.v));
        if ((p2.array() < c.lo.array()).any() || (p2.array() > c.hi.array()).any()) continue;
        bool hit = false;
        for (const auto& loop : c.loops) hit = hit || inside_polygon(loop, p2);
        if (hit) nearest = s, ids[size_t(y) * size_t(w) + size_t(x)] = c.id;
      }
    }
  PlaneOverlay out;
  out.rgb = rgb.clone();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int id = ids[size_t(y) * size_t(w) + size_t(x)];
      const auto differs = [&](int xx, int yy) {
        return xx >= 0 && yy >= 0 && xx < w && yy < h && ids[size_t(yy) * size_t(w) + size_t(xx)] != id;
      };
      if (id < 0) continue;
      ++out.covered;
      const std::array<uint8_t, 3> c = instance_color(id);
      const bool border =
          o.outlines && (differs(x + 1, y) || differs(x - 1, y) || differs(x, y + 1) || differs(x, y - 1));
      const double a = border ? 1.0 : o.alpha;
      cv::Vec3b& px = out.rgb.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) px[k] = uint8_t(std::lround((1 - a) * px[k] + a * c[size_t(k)]));
    }
  return out;
}

void write_rgb_png(const std::string& path, const cv::Mat& rgb) {
  if (rgb.empty() || rgb.type() != CV_8UC3) throw Error(path + ": the image to write must be RGB8");
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<uchar> png;
  if (!cv::imencode(".png", bgr, png)) throw Error(path + ": PNG encoding failed");
  write_file_atomically(
      path,
      [&](std::ostream& out) { out.write(reinterpret_cast<const char*>(png.data()), long(png.size())); },
      true);
}

}  // namespace uniplane::host
