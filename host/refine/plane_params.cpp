#include "host/refine/plane_params.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "engine/util/error.h"
#include "host/planes/polygon_triangulation.h"

namespace uniplane::host {

namespace {

using Eigen::Vector3d;

Vector3d get3(const std::vector<float>& v, int64_t i) {
  return {v[size_t(3 * i)], v[size_t(3 * i + 1)], v[size_t(3 * i + 2)]};
}
void set3(std::vector<float>& v, int64_t i, const Vector3d& x) {
  for (int j = 0; j < 3; ++j) v[size_t(3 * i + j)] = float(x[j]);
}

// The plane's boundary loops (polygons, else its mesh's triangles as loops).
std::vector<std::vector<Vector3d>> boundary_loops(const Plane& plane) {
  if (!plane.polygons.empty()) return plane.polygons;
  std::vector<std::vector<Vector3d>> loops;
  for (const auto& f : plane.faces)
    loops.push_back(
        {plane.vertices[size_t(f[0])], plane.vertices[size_t(f[1])], plane.vertices[size_t(f[2])]});
  return loops;
}

// Farthest crossing of the ray c + s·dir (s > 0, in-plane 2D) with any loop edge; 0 when none.
double farthest_crossing(const std::vector<std::vector<Eigen::Vector2d>>& loops, const Eigen::Vector2d& dir) {
  double best = 0;
  for (const auto& loop : loops)
    for (size_t k = 0; k < loop.size(); ++k) {
      const Eigen::Vector2d a = loop[k], b = loop[(k + 1) % loop.size()], e = b - a;
      const double den = dir.x() * e.y() - dir.y() * e.x();
      if (std::abs(den) < 1e-12) continue;
      const double s = (a.x() * e.y() - a.y() * e.x()) / den;      // along dir
      const double w = (a.x() * dir.y() - a.y() * dir.x()) / den;  // along the edge
      if (s > 0 && w >= 0 && w <= 1) best = std::max(best, s);
    }
  return best;
}

}  // namespace

PlaneParams plane_params_from_set(const PlaneSet& set, const PlaneModelShape& shape,
                                  const std::string& what) {
  if (shape.bins < 3 || shape.bins > ops::kMaxRasterBins || shape.tex_angles < 1 || shape.tex_rings < 2 ||
      shape.tex_angles * shape.tex_rings > ops::kMaxRasterTexels)
    throw Error(what + ": the plane model needs 3.." + std::to_string(ops::kMaxRasterBins) +
                " boundary bins, T >= 1, R >= 2 and T·R <= " + std::to_string(ops::kMaxRasterTexels) +
                " texels");
  PlaneParams p;
  p.shape = shape;
  const double two_pi = 2 * std::numbers::pi;
  for (const Plane& plane : set.planes) {
    const auto loops = boundary_loops(plane);
    std::vector<Vector3d> points;
    for (const auto& l : loops) points.insert(points.end(), l.begin(), l.end());
    if (points.size() < 3) continue;
    const Vector3d n = plane.normal.normalized();
    Vector3d mean = Vector3d::Zero();
    for (const auto& x : points) mean += x;
    mean /= double(points.size());
    const Vector3d c = mean - (n.dot(mean) + plane.offset) * n;
    // The principal in-plane axis of the boundary points.
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& x : points) {
      const Vector3d q = (x - c) - n.dot(x - c) * n;
      cov += q * q.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Vector3d u = eig.eigenvectors().col(2);
    u = (u - n.dot(u) * n).normalized();
    if (!u.allFinite()) u = plane_basis(n).first;
    const Vector3d v = n.cross(u);
    std::vector<std::vector<Eigen::Vector2d>> loops2;
    for (const auto& l : loops) {
      loops2.emplace_back();
      for (const auto& x : l) loops2.back().emplace_back((x - c).dot(u), (x - c).dot(v));
    }
    std::vector<float> radii;
    double reach = 0;
    for (int64_t k = 0; k < shape.bins; ++k) {
      const double th = two_pi * double(k) / double(shape.bins);
      const double r = farthest_crossing(loops2, {std::cos(th), std::sin(th)});
      radii.push_back(float(r));
      reach = std::max(reach, r);
    }
    if (reach < 1e-3) continue;
    p.ids.push_back(plane.id);
    for (int j = 0; j < 3; ++j) {
      p.normals.push_back(float(n[j]));
      p.centres.push_back(float(c[j]));
      p.axes.push_back(float(u[j]));
    }
    p.offsets.push_back(float(plane.offset));
    p.radii.insert(p.radii.end(), radii.begin(), radii.end());
    for (int64_t t = 0; t < shape.tex_angles * shape.tex_rings; ++t)
      for (int j = 0; j < 3; ++j) p.texture.push_back(float(plane.color[size_t(j)]) / 255.0f);
    p.texture_radius.push_back(float(reach));
  }
  if (p.ids.empty()) throw Error(what + ": no plane has a boundary of non-zero extent to refine");
  if (p.planes() > ops::kMaxRasterPlanes)
    throw Error(what + ": " + std::to_string(p.planes()) + " planes; refinement renders at most " +
                std::to_string(ops::kMaxRasterPlanes));
  return p;
}

void project_plane_params(PlaneParams& p, float min_radius) {
  for (int64_t i = 0; i < p.planes(); ++i) {
    // Normalising n divides d by the same length, so the plane itself does not move.
    const Vector3d raw = get3(p.normals, i);
    const Vector3d n = raw.normalized();
    p.offsets[size_t(i)] = float(double(p.offsets[size_t(i)]) / raw.norm());
    Vector3d u = get3(p.axes, i);
    u = (u - n.dot(u) * n).normalized();
    const Vector3d c = get3(p.centres, i);
    set3(p.normals, i, n);
    set3(p.axes, i, u);
    set3(p.centres, i, c - (n.dot(c) + double(p.offsets[size_t(i)])) * n);
  }
  for (float& r : p.radii) r = std::max(r, min_radius);
  for (float& c : p.texture) c = std::clamp(c, 0.0f, 1.0f);
}

ops::RasterPlanes upload_plane_params(vk::Context& ctx, const PlaneParams& p) {
  const int64_t n = p.planes();
  return {Tensor::from(ctx, {n, 3}, p.normals, "refine.normals"),
          Tensor::from(ctx, {n}, p.offsets, "refine.offsets"),
          Tensor::from(ctx, {n, 3}, p.centres, "refine.centres"),
          Tensor::from(ctx, {n, 3}, p.axes, "refine.axes"),
          Tensor::from(ctx, {n, p.shape.bins}, p.radii, "refine.radii"),
          Tensor::from(ctx, {n, p.shape.tex_angles, p.shape.tex_rings, 3}, p.texture, "refine.texture"),
          Tensor::from(ctx, {n}, p.texture_radius, "refine.texture_radius")};
}

std::vector<Vector3d> boundary_polygon(const PlaneParams& p, int64_t i) {
  const Vector3d n = get3(p.normals, i), u = get3(p.axes, i), v = n.cross(u), c = get3(p.centres, i);
  std::vector<Vector3d> loop;
  for (int64_t k = 0; k < p.shape.bins; ++k) {
    const double th = 2 * std::numbers::pi * double(k) / double(p.shape.bins);
    const double r = p.radii[size_t(i * p.shape.bins + k)];
    loop.push_back(c + r * (std::cos(th) * u + std::sin(th) * v));
  }
  return loop;
}

PlaneSet plane_set_from_params(const PlaneSet& base, const PlaneParams& p) {
  PlaneSet out;
  for (const Plane& plane : base.planes) {
    const auto it = std::find(p.ids.begin(), p.ids.end(), plane.id);
    if (it == p.ids.end()) {
      out.planes.push_back(plane);
      continue;
    }
    const int64_t i = it - p.ids.begin();
    Plane q = plane;
    q.normal = get3(p.normals, i).normalized();
    q.offset = p.offsets[size_t(i)];
    q.polygons = {boundary_polygon(p, i)};
    q.vertices.clear();
    q.faces.clear();
    q.texture.reset();
    const int64_t texels = p.shape.tex_angles * p.shape.tex_rings;
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int64_t t = 0; t < texels; ++t) s += p.texture[size_t(3 * (i * texels + t) + j)];
      q.color[size_t(j)] = uint8_t(std::lround(255.0 * std::clamp(s / double(texels), 0.0, 1.0)));
    }
    mesh_from_polygons(q);
    out.planes.push_back(std::move(q));
  }
  return out;
}

}  // namespace uniplane::host
