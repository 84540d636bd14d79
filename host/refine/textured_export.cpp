#include "host/refine/textured_export.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace uniplane::host {

using Eigen::Vector3d;

Vector3d polar_texture_colour(const PlaneParams& p, int64_t i, double theta, double r) {
  const int64_t T = p.shape.tex_angles, R = p.shape.tex_rings;
  const double st = theta * double(T) / (2 * std::numbers::pi), ft = std::floor(st), wt = st - ft;
  const int64_t t0 = ((int64_t(ft) % T) + T) % T, t1 = (t0 + 1) % T;
  const double extent = p.texture_radius[size_t(i)], last = double(R - 1);
  const double sr = (R > 1 && extent > 0) ? r * last / extent : last;
  int64_t j0 = R - 1;
  double wr = 0;
  if (sr < last) {
    j0 = int64_t(std::floor(sr));
    wr = sr - double(j0);
  }
  const int64_t j1 = std::min(j0 + 1, R - 1);
  const auto texel = [&](int64_t t, int64_t j) {
    const size_t e = size_t(3 * ((i * T + t) * R + j));
    return Vector3d(p.texture[e], p.texture[e + 1], p.texture[e + 2]);
  };
  return (1 - wr) * ((1 - wt) * texel(t0, j0) + wt * texel(t1, j0)) +
         wr * ((1 - wt) * texel(t0, j1) + wt * texel(t1, j1));
}

PlaneSet textured_plane_set(const PlaneSet& base, const PlaneParams& p, int texture_size) {
  PlaneSet out = plane_set_from_params(base, p);
  for (Plane& plane : out.planes) {
    const auto it = std::find(p.ids.begin(), p.ids.end(), plane.id);
    if (it == p.ids.end()) continue;
    const int64_t i = it - p.ids.begin();
    const Vector3d n(p.normals[size_t(3 * i)], p.normals[size_t(3 * i + 1)], p.normals[size_t(3 * i + 2)]);
    const Vector3d u(p.axes[size_t(3 * i)], p.axes[size_t(3 * i + 1)], p.axes[size_t(3 * i + 2)]);
    const Vector3d c(p.centres[size_t(3 * i)], p.centres[size_t(3 * i + 1)], p.centres[size_t(3 * i + 2)]);
    const Vector3d v = n.cross(u);
    const auto loop = boundary_polygon(p, i);
    double amin = 0, amax = 0, bmin = 0, bmax = 0;
    for (const auto& x : loop) {
      const double a = (x - c).dot(u), b = (x - c).dot(v);
      amin = std::min(amin, a), amax = std::max(amax, a), bmin = std::min(bmin, b), bmax = std::max(bmax, b);
    }
    const double span = std::max({amax - amin, bmax - bmin, 1e-6});
    PlaneTexture tex;
    tex.image.width = std::max(2, int(std::lround(texture_size * (amax - amin) / span)));
    tex.image.height = std::max(2, int(std::lround(texture_size * (bmax - bmin) / span)));
    tex.image.rgb.resize(size_t(tex.image.width * tex.image.height * 3));
    for (int row = 0; row < tex.image.height; ++row)
      for (int col = 0; col < tex.image.width; ++col) {
        const double a = amin + (col + 0.5) * (amax - amin) / tex.image.width;
        const double b = bmax - (row + 0.5) * (bmax - bmin) / tex.image.height;
        double th = std::atan2(b, a);
        if (th < 0) th += 2 * std::numbers::pi;
        const Vector3d rgb = polar_texture_colour(p, i, th, std::hypot(a, b));
        for (int j = 0; j < 3; ++j)
          tex.image.rgb[size_t((row * tex.image.width + col) * 3 + j)] =
              uint8_t(std::lround(255.0 * std::clamp(rgb[j], 0.0, 1.0)));
      }
    plane.vertices = {c};
    plane.vertices.insert(plane.vertices.end(), loop.begin(), loop.end());
    plane.faces.clear();
    const int k = int(loop.size());
    for (int j = 0; j < k; ++j) plane.faces.emplace_back(0, 1 + j, 1 + (j + 1) % k);
    for (const auto& x : plane.vertices) {
      const double a = (x - c).dot(u), b = (x - c).dot(v);
      tex.uv.emplace_back(float((a - amin) / (amax - amin)), float((bmax - b) / (bmax - bmin)));
    }
    plane.texture = std::move(tex);
  }
  return out;
}

}  // namespace uniplane::host
