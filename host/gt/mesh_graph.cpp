#include "host/gt/mesh_graph.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "engine/util/error.h"

namespace uniplane::host {

MeshGraph build_mesh_graph(const PlyMesh& mesh) {
  const size_t nv = mesh.vertices.size();
  MeshGraph g;
  g.normals.assign(nv, Eigen::Vector3d::Zero());
  g.face_area.resize(mesh.faces.size());
  std::vector<std::pair<int, int>> edges;
  edges.reserve(mesh.faces.size() * 6);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& t = mesh.faces[f];
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || size_t(t[k]) >= nv)
        throw Error("mesh graph: face " + std::to_string(f) + " refers to vertex " + std::to_string(t[k]) +
                    " of " + std::to_string(nv));
    const Eigen::Vector3d c = (mesh.vertices[size_t(t[1])] - mesh.vertices[size_t(t[0])])
                                  .cross(mesh.vertices[size_t(t[2])] - mesh.vertices[size_t(t[0])]);
    g.face_area[f] = 0.5 * c.norm();
    for (int k = 0; k < 3; ++k) {
      g.normals[size_t(t[k])] += c;  // |c| = 2 area: area weighting
      edges.emplace_back(t[k], t[(k + 1) % 3]);
      edges.emplace_back(t[(k + 1) % 3], t[k]);
    }
  }
  for (auto& n : g.normals)
    if (const double len = n.norm(); len > 0) n /= len;
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  g.offsets.assign(nv + 1, 0);
  for (const auto& e : edges) ++g.offsets[size_t(e.first) + 1];
  for (size_t v = 0; v < nv; ++v) g.offsets[v + 1] += g.offsets[v];
  g.neighbours.reserve(edges.size());
  for (const auto& e : edges) g.neighbours.push_back(e.second);  // sorted by first: CSR order
  return g;
}

PlaneFit fit_plane(const PlaneMoments& m, const Eigen::Vector3d& orientation) {
  if (m.n < 3) throw Error("fit_plane: " + std::to_string(int(m.n)) + " points, a plane needs 3");
  const Eigen::Vector3d mean = m.sum / m.n;
  const Eigen::Matrix3d cov = m.outer / m.n - mean * mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  PlaneFit fit;
  fit.normal = eig.eigenvectors().col(0).normalized();
  if (fit.normal.dot(orientation) < 0) fit.normal = -fit.normal;
  fit.offset = -fit.normal.dot(mean);
  fit.rms = std::sqrt(std::max(0.0, eig.eigenvalues()[0]));
  return fit;
}

}  // namespace uniplane::host
