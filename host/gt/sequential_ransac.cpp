#include "host/gt/sequential_ransac.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include "engine/util/error.h"
#include "host/gt/mesh_graph.h"

namespace uniplane::host {

namespace {

uint64_t splitmix(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// The rounds on points with unit normals (zero = unusable) and a neighbour graph (CSR); returns the label
// per point (-1: none) and the planes' fits, in the order found.
std::vector<int> ransac_rounds(const std::vector<Eigen::Vector3d>& points,
                               const std::vector<Eigen::Vector3d>& normals, const std::vector<int>& offsets,
                               const std::vector<int>& neighbours, const SequentialRansacOptions& o,
                               std::vector<MeshPlane>& planes) {
  if (o.iterations < 1 || !(o.distance > 0) || !(o.normal_angle_deg > 0) || o.min_proposal_vertices < 3)
    throw Error("sequential RANSAC: iterations >= 1, distance and angle > 0, proposals of >= 3 vertices");
  const double cos_angle = std::cos(o.normal_angle_deg * M_PI / 180.0);
  const size_t nv = points.size();
  std::vector<int> label(nv, -1);
  std::vector<int> remaining;
  for (size_t v = 0; v < nv; ++v)
    if (normals[v].squaredNorm() > 0) remaining.push_back(int(v));
  uint64_t rng = o.seed;
  auto accepts = [&](const PlaneFit& p, int v) {
    const Eigen::Vector3d& x = points[size_t(v)];
    return std::abs(p.normal.dot(x) + p.offset) < o.distance && normals[size_t(v)].dot(p.normal) >= cos_angle;
  };
  std::vector<int> component_of(nv, -1);
  while (remaining.size() >= o.min_proposal_vertices && planes.size() < o.max_planes) {
    std::vector<int> scored = remaining;
    if (scored.size() > o.score_sample) {
      for (size_t i = 0; i < o.score_sample; ++i)
        std::swap(scored[i], scored[i + splitmix(rng) % (scored.size() - i)]);
      scored.resize(o.score_sample);
    }
    PlaneFit best;
    size_t best_score = 0;
    for (int it = 0; it < o.iterations; ++it) {
      const int v = remaining[splitmix(rng) % remaining.size()];
      PlaneFit p;
      p.normal = normals[size_t(v)];
      p.offset = -p.normal.dot(points[size_t(v)]);
      size_t score = 0;
      for (int u : scored) score += accepts(p, u);
      if (score > best_score) best_score = score, best = p;
    }
    // The best proposal's inliers among all remaining points, then its largest connected part.
    std::vector<char> inlier(nv, 0);
    for (int u : remaining) inlier[size_t(u)] = accepts(best, u);
    std::vector<int> largest;
    std::fill(component_of.begin(), component_of.end(), -1);
    int components = 0;
    for (int s : remaining) {
      if (!inlier[size_t(s)] || component_of[size_t(s)] >= 0) continue;
      std::vector<int> comp{s};
      component_of[size_t(s)] = components;
      for (size_t q = 0; q < comp.size(); ++q) {
        const int v = comp[q];
        for (int k = offsets[size_t(v)]; k < offsets[size_t(v) + 1]; ++k) {
          const int u = neighbours[size_t(k)];
          if (inlier[size_t(u)] && component_of[size_t(u)] < 0)
            component_of[size_t(u)] = components, comp.push_back(u);
        }
      }
      ++components;
      if (comp.size() > largest.size()) largest = std::move(comp);
    }
    if (largest.size() < o.min_proposal_vertices) break;
    PlaneMoments m;
    Eigen::Vector3d orientation = Eigen::Vector3d::Zero();
    for (int v : largest) m.add(points[size_t(v)]), orientation += normals[size_t(v)];
    MeshPlane plane;
    plane.plane = fit_plane(m, orientation);
    const int id = int(planes.size());
    for (int v : largest) label[size_t(v)] = id;
    planes.push_back(std::move(plane));
    std::erase_if(remaining, [&](int v) { return label[size_t(v)] >= 0; });
  }
  return label;
}

// Planes below the final point minimum become non-planar; the rest keep their order.
PlaneSegmentation keep_large_planes(const std::vector<int>& label, const std::vector<MeshPlane>& planes,
                                    const SequentialRansacOptions& o) {
  PlaneSegmentation out;
  std::vector<int> new_index(planes.size(), -1);
  for (size_t i = 0; i < planes.size(); ++i)
    if (planes[i].vertices.size() >= o.min_plane_vertices) {
      new_index[i] = int(out.planes.size());
      out.planes.push_back(planes[i]);
    }
  out.vertex_plane.resize(label.size());
  for (size_t v = 0; v < label.size(); ++v)
    out.vertex_plane[v] = label[v] < 0 ? -1 : new_index[size_t(label[v])];
  return out;
}

}  // namespace

PlaneSegmentation sequential_ransac(const PlyMesh& mesh, const SequentialRansacOptions& o) {
  const MeshGraph g = build_mesh_graph(mesh);
  std::vector<MeshPlane> planes;
  const std::vector<int> label = ransac_rounds(mesh.vertices, g.normals, g.offsets, g.neighbours, o, planes);
  collect_plane_members(mesh, label, planes);
  return keep_large_planes(label, planes, o);
}

PlaneSegmentation sequential_ransac(const PointGraph& cloud, const SequentialRansacOptions& o) {
  const size_t n = cloud.points.size();
  if (cloud.normals.size() != n || cloud.offsets.size() != n + 1 ||
      size_t(cloud.offsets.back()) != cloud.neighbours.size())
    throw Error("sequential RANSAC: " + std::to_string(n) + " points need as many normals and a CSR of " +
                std::to_string(n + 1) + " offsets ending at the neighbour count");
  for (int u : cloud.neighbours)
    if (u < 0 || size_t(u) >= n) throw Error("sequential RANSAC: a neighbour index is out of range");
  std::vector<MeshPlane> planes;
  const std::vector<int> label =
      ransac_rounds(cloud.points, cloud.normals, cloud.offsets, cloud.neighbours, o, planes);
  for (size_t v = 0; v < n; ++v)
    if (label[v] >= 0) planes[size_t(label[v])].vertices.push_back(int(v));
  return keep_large_planes(label, planes, o);
}

}  // namespace uniplane::host
