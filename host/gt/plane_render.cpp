#include "host/gt/plane_render.h"

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/util/error.h"
#include "host/export/ply_writer.h"
#include "host/util/atomic_file.h"

namespace uniplane::host {

size_t render_plane_mesh_png(const std::string& path, const PlyMesh& mesh, const std::vector<int>& ids,
                             const PlaneRenderOptions& o) {
  if (mesh.vertices.empty() || mesh.faces.empty()) throw Error(path + ": nothing to render (empty mesh)");
  if (ids.size() != mesh.vertices.size()) throw Error(path + ": one plane id per vertex is needed");
  if (o.width < 8 || o.height < 8 || !(o.fov_deg > 1 && o.fov_deg < 170) || !(o.view_direction.norm() > 0))
    throw Error(path + ": bad render options (size, field of view or view direction)");
  Eigen::Vector3d lo = mesh.vertices[0], hi = lo;
  for (const auto& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * (hi - lo).norm(), 1e-3);
  const double focal = 0.5 * std::min(o.width, o.height) / std::tan(0.5 * o.fov_deg * M_PI / 180.0);
  const Eigen::Vector3d fwd = o.view_direction.normalized();
  const double distance = radius / std::sin(0.5 * o.fov_deg * M_PI / 180.0);
  const Eigen::Vector3d eye = centre - distance * fwd;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(fwd.dot(up)) > 0.999) up = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d right = fwd.cross(up).normalized(), down = fwd.cross(right);
  // Camera coordinates (x right, y down, z forward), then pixels: the projected extent is centred and
  // scaled to fill 90% of the image (the bounding sphere alone leaves most of it empty).
  std::vector<Eigen::Vector3d> cam(mesh.vertices.size());
  Eigen::Vector2d plo(1e300, 1e300), phi(-1e300, -1e300);
  for (size_t i = 0; i < cam.size(); ++i) {
    const Eigen::Vector3d d = mesh.vertices[i] - eye;
    const double z = d.dot(fwd);
    cam[i] = Eigen::Vector3d(focal * d.dot(right) / z, focal * d.dot(down) / z, z);
    plo = plo.cwiseMin(cam[i].head<2>());
    phi = phi.cwiseMax(cam[i].head<2>());
  }
  const Eigen::Vector2d extent = (phi - plo).cwiseMax(Eigen::Vector2d::Constant(1e-9)),
                        mid = 0.5 * (plo + phi);
  const double scale = 0.9 * std::min(o.width / extent.x(), o.height / extent.y());
  for (auto& c : cam)
    c.head<2>() = Eigen::Vector2d(0.5 * o.width, 0.5 * o.height) + scale * (c.head<2>() - mid);
  const Eigen::Vector3d light = (-fwd + 0.6 * Eigen::Vector3d::UnitZ()).normalized();
  cv::Mat image(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<float> zbuf(size_t(o.width) * size_t(o.height), std::numeric_limits<float>::infinity());
  size_t covered = 0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d &a = cam[size_t(f[0])], &b = cam[size_t(f[1])], &c = cam[size_t(f[2])];
    if (a.z() <= 1e-6 || b.z() <= 1e-6 || c.z() <= 1e-6) continue;
    const Eigen::Vector3d n = (mesh.vertices[size_t(f[1])] - mesh.vertices[size_t(f[0])])
                                  .cross(mesh.vertices[size_t(f[2])] - mesh.vertices[size_t(f[0])]);
    if (n.norm() == 0) continue;
    const double shade = 0.35 + 0.65 * std::abs(n.normalized().dot(light));
    const int id = ids[size_t(f[0])];
    const std::array<uint8_t, 3> rgb = id >= 0 ? instance_color(id) : std::array<uint8_t, 3>{150, 150, 150};
    const cv::Vec3b bgr(uint8_t(rgb[2] * shade), uint8_t(rgb[1] * shade), uint8_t(rgb[0] * shade));
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(area) < 1e-12) continue;
    const int x0 = std::max(0, int(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(o.width - 1, int(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, int(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(o.height - 1, int(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w0 = ((b.x() - px) * (c.y() - py) - (c.x() - px) * (b.y() - py)) / area;
        const double w1 = ((c.x() - px) * (a.y() - py) - (a.x() - px) * (c.y() - py)) / area;
        const double w2 = 1.0 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const float z = float(w0 * a.z() + w1 * b.z() + w2 * c.z());
        float& zb = zbuf[size_t(y) * size_t(o.width) + size_t(x)];
        if (z >= zb) continue;
        if (std::isinf(zb)) ++covered;
        zb = z;
        image.at<cv::Vec3b>(y, x) = bgr;
      }
  }
  std::vector<uchar> png;
  if (!cv::imencode(".png", image, png)) throw Error(path + ": PNG encoding failed");
  write_file_atomically(
      path,
      [&](std::ostream& out) { out.write(reinterpret_cast<const char*>(png.data()), long(png.size())); },
      true);
  return covered;
}

size_t render_planes_png(const std::string& path, const PlaneSet& set, const PlaneRenderOptions& options) {
  const PlyMesh mesh = planarrecon_mesh(set);
  return render_plane_mesh_png(path, mesh, vertex_plane_ids(mesh, path), options);
}

}  // namespace uniplane::host
