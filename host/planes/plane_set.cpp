#include "host/planes/plane_set.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "engine/util/error.h"

namespace uniplane::host {

namespace {

bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

std::string plane_name(const std::string& what, const Plane& p, size_t index) {
  return what + ": plane " + std::to_string(p.id) + " (entry " + std::to_string(index) + ")";
}

}  // namespace

double Plane::area() const {
  double a = 0.0;
  for (const auto& f : faces)
    a += 0.5 * (vertices[f[1]] - vertices[f[0]]).cross(vertices[f[2]] - vertices[f[0]]).norm();
  return a;
}

Eigen::Vector3d Plane::centroid() const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double total = 0.0;
  for (const auto& f : faces) {
    const double a = 0.5 * (vertices[f[1]] - vertices[f[0]]).cross(vertices[f[2]] - vertices[f[0]]).norm();
    sum += a * (vertices[f[0]] + vertices[f[1]] + vertices[f[2]]) / 3.0;
    total += a;
  }
  if (total > 0.0) return sum / total;
  // No area: fall back to the mean of whatever points the plane has.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  size_t n = 0;
  for (const auto& v : vertices) mean += v, ++n;
  for (const auto& poly : polygons)
    for (const auto& v : poly) mean += v, ++n;
  return n ? Eigen::Vector3d(mean / double(n)) : mean;
}

double Plane::max_plane_distance() const {
  double worst = 0.0;
  for (const auto& v : vertices) worst = std::max(worst, std::abs(normal.dot(v) + offset));
  for (const auto& poly : polygons)
    for (const auto& v : poly) worst = std::max(worst, std::abs(normal.dot(v) + offset));
  return worst;
}

size_t PlaneSet::total_vertices() const {
  size_t n = 0;
  for (const auto& p : planes) n += p.vertices.size();
  return n;
}

size_t PlaneSet::total_faces() const {
  size_t n = 0;
  for (const auto& p : planes) n += p.faces.size();
  return n;
}

const Plane* PlaneSet::find(int id) const {
  for (const auto& p : planes)
    if (p.id == id) return &p;
  return nullptr;
}

void validate_plane_set(const PlaneSet& set, const std::string& what, const PlaneValidationOptions& options) {
  std::set<int> ids;
  for (size_t i = 0; i < set.planes.size(); ++i) {
    const Plane& p = set.planes[i];
    const std::string name = plane_name(what, p, i);
    if (p.id < 0) throw Error(name + ": the id must be >= 0");
    if (!ids.insert(p.id).second) throw Error(name + ": the id is used by another plane");
    if (!finite(p.normal) || !std::isfinite(p.offset))
      throw Error(name + ": the normal or offset is not finite");
    if (std::abs(p.normal.norm() - 1.0) > options.normal_tolerance) {
      std::ostringstream s;
      s << name << ": the normal has length " << p.normal.norm() << ", not 1 (tolerance "
        << options.normal_tolerance << ")";
      throw Error(s.str());
    }
    if (!std::isfinite(p.score)) throw Error(name + ": the score is not finite");
    for (size_t v = 0; v < p.vertices.size(); ++v)
      if (!finite(p.vertices[v])) throw Error(name + ": vertex " + std::to_string(v) + " is not finite");
    const long nv = long(p.vertices.size());
    for (size_t f = 0; f < p.faces.size(); ++f)
      for (int k = 0; k < 3; ++k)
        if (p.faces[f][k] < 0 || p.faces[f][k] >= nv)
          throw Error(name + ": face " + std::to_string(f) + " refers to vertex " +
                      std::to_string(p.faces[f][k]) + " but the mesh has " + std::to_string(nv) +
                      " vertices");
    for (size_t k = 0; k < p.polygons.size(); ++k) {
      if (p.polygons[k].size() < 3)
        throw Error(name + ": polygon " + std::to_string(k) + " has fewer than 3 vertices");
      for (const auto& v : p.polygons[k])
        if (!finite(v)) throw Error(name + ": polygon " + std::to_string(k) + " has a non-finite vertex");
    }
    if (p.texture) {
      const auto& t = *p.texture;
      if (t.image.width <= 0 || t.image.height <= 0 ||
          t.image.rgb.size() != size_t(t.image.width) * size_t(t.image.height) * 3)
        throw Error(name + ": the texture is " + std::to_string(t.image.width) + "x" +
                    std::to_string(t.image.height) + " but holds " + std::to_string(t.image.rgb.size()) +
                    " bytes (RGB8 needs width*height*3)");
      if (t.uv.size() != p.vertices.size())
        throw Error(name + ": the texture has " + std::to_string(t.uv.size()) + " UVs for " +
                    std::to_string(p.vertices.size()) + " vertices (one UV per vertex)");
      for (const auto& uv : t.uv)
        if (!uv.allFinite()) throw Error(name + ": a texture UV is not finite");
    }
    if (options.plane_distance_tolerance > 0.0) {
      const double worst = p.max_plane_distance();
      if (worst > options.plane_distance_tolerance) {
        std::ostringstream s;
        s << name << ": a vertex lies " << worst << " m from the plane (tolerance "
          << options.plane_distance_tolerance << " m)";
        throw Error(s.str());
      }
    }
  }
}

std::array<uint8_t, 3> instance_color(int id) {
  // Hue steps by the golden ratio so neighbouring ids get distant hues; fixed saturation and value.
  const double h = std::fmod(0.1 + 0.618033988749895 * double(std::max(id, 0)), 1.0) * 6.0;
  const double s = 0.65, v = 0.95;
  const int sector = int(h) % 6;
  const double f = h - std::floor(h);
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = 0, g = 0, b = 0;
  switch (sector) {
    case 0:
      r = v, g = t, b = p;
      break;
    case 1:
      r = q, g = v, b = p;
      break;
    case 2:
      r = p, g = v, b = t;
      break;
    case 3:
      r = p, g = q, b = v;
      break;
    case 4:
      r = t, g = p, b = v;
      break;
    default:
      r = v, g = p, b = q;
      break;
  }
  auto to8 = [](double x) { return uint8_t(std::lround(std::clamp(x, 0.0, 1.0) * 255.0)); };
  return {to8(r), to8(g), to8(b)};
}

}  // namespace uniplane::host
