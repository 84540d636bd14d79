#include "host/gt/plane_segmentation.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <numeric>

#include "engine/util/error.h"

namespace uniplane::host {

namespace {

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  size_t below(size_t n) { return size_t(next() % n); }

 private:
  uint64_t state_;
};

double deg_cos(double deg) {
  return std::cos(deg * M_PI / 180.0);
}

double plane_distance(const PlaneFit& p, const Eigen::Vector3d& x) {
  return std::abs(p.normal.dot(x) + p.offset);
}

PlaneMoments moments_of(const PlyMesh& mesh, const std::vector<int>& members) {
  PlaneMoments m;
  for (int v : members) m.add(mesh.vertices[size_t(v)]);
  return m;
}

Eigen::Vector3d mean_normal(const MeshGraph& g, const std::vector<int>& members) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (int v : members) n += g.normals[size_t(v)];
  return n;
}

// Stage 1: regions grown from the flattest vertices first.
std::vector<std::vector<int>> grow_regions(const PlyMesh& mesh, const MeshGraph& g,
                                           const PlaneSegmentationOptions& o, std::vector<int>& label) {
  const size_t nv = mesh.vertices.size();
  std::vector<double> bend(nv, 0.0);
  for (size_t v = 0; v < nv; ++v) {
    const size_t deg = g.degree(int(v));
    for (int k = g.offsets[v]; k < g.offsets[v + 1]; ++k)
      bend[v] += 1.0 - g.normals[v].dot(g.normals[size_t(g.neighbours[size_t(k)])]);
    bend[v] = deg ? bend[v] / double(deg) : 2.0;
  }
  std::vector<int> order(nv);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return bend[size_t(a)] < bend[size_t(b)]; });
  const double cos_grow = deg_cos(o.grow_angle_deg);
  std::vector<char> tried(nv, 0);
  std::vector<std::vector<int>> regions;
  std::deque<int> queue;
  for (int seed : order) {
    if (label[size_t(seed)] >= 0 || tried[size_t(seed)] || g.normals[size_t(seed)].squaredNorm() == 0)
      continue;
    const int r = int(regions.size());
    std::vector<int> members{seed};
    label[size_t(seed)] = r;
    PlaneMoments m;
    m.add(mesh.vertices[size_t(seed)]);
    PlaneFit plane;
    plane.normal = g.normals[size_t(seed)];
    plane.offset = -plane.normal.dot(mesh.vertices[size_t(seed)]);
    double last_fit = 1;
    queue.assign(1, seed);
    while (!queue.empty()) {
      const int v = queue.front();
      queue.pop_front();
      for (int k = g.offsets[size_t(v)]; k < g.offsets[size_t(v) + 1]; ++k) {
        const int u = g.neighbours[size_t(k)];
        if (label[size_t(u)] >= 0) continue;
        if (g.normals[size_t(u)].dot(plane.normal) < cos_grow) continue;
        if (plane_distance(plane, mesh.vertices[size_t(u)]) > o.fit_distance) continue;
        label[size_t(u)] = r;
        members.push_back(u);
        m.add(mesh.vertices[size_t(u)]);
        queue.push_back(u);
        if (m.n >= 2 * last_fit && m.n >= 10) {
          plane = fit_plane(m, plane.normal);
          last_fit = m.n;
        }
      }
    }
    if (members.size() < o.min_vertices) {
      for (int v : members) label[size_t(v)] = -1, tried[size_t(v)] = 1;
      continue;
    }
    regions.push_back(std::move(members));
  }
  return regions;
}

// Stage 2: RANSAC plane of a region, refined by least squares on its inliers; returns the inliers.
std::vector<int> ransac_refit(const PlyMesh& mesh, const MeshGraph& g, const std::vector<int>& members,
                              const PlaneSegmentationOptions& o, SplitMix64& rng) {
  const Eigen::Vector3d orientation = mean_normal(g, members);
  auto inliers_of = [&](const PlaneFit& p) {
    std::vector<int> in;
    for (int v : members)
      if (plane_distance(p, mesh.vertices[size_t(v)]) <= o.fit_distance) in.push_back(v);
    return in;
  };
  PlaneFit best = fit_plane(moments_of(mesh, members), orientation);
  size_t best_count = inliers_of(best).size();
  for (int it = 0; it < o.ransac_iterations; ++it) {
    const Eigen::Vector3d& a = mesh.vertices[size_t(members[rng.below(members.size())])];
    const Eigen::Vector3d& b = mesh.vertices[size_t(members[rng.below(members.size())])];
    const Eigen::Vector3d& c = mesh.vertices[size_t(members[rng.below(members.size())])];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    PlaneFit p;
    p.normal = n.normalized();
    if (p.normal.dot(orientation) < 0) p.normal = -p.normal;
    p.offset = -p.normal.dot(a);
    size_t count = 0;
    for (int v : members) count += plane_distance(p, mesh.vertices[size_t(v)]) <= o.fit_distance;
    if (count > best_count) best = p, best_count = count;
  }
  std::vector<int> in = inliers_of(best);
  for (int round = 0; round < 2 && in.size() >= 3; ++round)
    in = inliers_of(fit_plane(moments_of(mesh, in), orientation));
  return in;
}

// Stage 3: greedy merging of adjacent, near-parallel segments whose union still fits one plane.
void merge_segments(const PlyMesh& mesh, const MeshGraph& g, const PlaneSegmentationOptions& o,
                    std::vector<std::vector<int>>& segments, std::vector<int>& label) {
  const double cos_merge = deg_cos(o.merge_angle_deg);
  for (bool merged = true; merged;) {
    merged = false;
    const size_t ns = segments.size();
    std::vector<PlaneMoments> mom(ns);
    std::vector<Eigen::Vector3d> orient(ns);
    std::vector<PlaneFit> fit(ns);
    for (size_t s = 0; s < ns; ++s) {
      if (segments[s].size() < 3) continue;
      mom[s] = moments_of(mesh, segments[s]);
      orient[s] = mean_normal(g, segments[s]);
      fit[s] = fit_plane(mom[s], orient[s]);
    }
    std::map<std::pair<int, int>, int> adjacent;
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
      const int a = label[v];
      if (a < 0) continue;
      for (int k = g.offsets[v]; k < g.offsets[v + 1]; ++k) {
        const int b = label[size_t(g.neighbours[size_t(k)])];
        if (b > a) ++adjacent[{a, b}];
      }
    }
    struct Candidate {
      double rms;
      int a, b;
      PlaneFit plane;
    };
    std::vector<Candidate> candidates;
    for (const auto& [pair, edges] : adjacent) {
      const auto [a, b] = pair;
      if (segments[size_t(a)].size() < 3 || segments[size_t(b)].size() < 3) continue;
      if (fit[size_t(a)].normal.dot(fit[size_t(b)].normal) < cos_merge) continue;
      PlaneMoments u = mom[size_t(a)];
      u.add(mom[size_t(b)]);
      const PlaneFit p = fit_plane(u, orient[size_t(a)] + orient[size_t(b)]);
      if (p.rms > 0.5 * o.fit_distance) continue;
      candidates.push_back({p.rms, a, b, p});
    }
    std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
      return std::tie(x.rms, x.a, x.b) < std::tie(y.rms, y.a, y.b);
    });
    std::vector<char> touched(ns, 0);
    for (const Candidate& c : candidates) {
      if (touched[size_t(c.a)] || touched[size_t(c.b)]) continue;
      bool holds = true;
      for (int s : {c.a, c.b})
        for (int v : segments[size_t(s)])
          if (plane_distance(c.plane, mesh.vertices[size_t(v)]) > o.fit_distance) {
            holds = false;
            break;
          }
      if (!holds) continue;
      touched[size_t(c.a)] = touched[size_t(c.b)] = 1;
      for (int v : segments[size_t(c.b)]) label[size_t(v)] = c.a;
      auto& into = segments[size_t(c.a)];
      into.insert(into.end(), segments[size_t(c.b)].begin(), segments[size_t(c.b)].end());
      segments[size_t(c.b)].clear();
      merged = true;
    }
  }
}

// Stage 4: a two-ring fringe of unlabelled vertices (the rounded edges of the mesh) joins the
// neighbouring segment whose plane is within half the fit distance.
void absorb_fringe(const PlyMesh& mesh, const MeshGraph& g, const PlaneSegmentationOptions& o,
                   std::vector<std::vector<int>>& segments, std::vector<int>& label) {
  std::vector<PlaneFit> fit(segments.size());
  for (size_t s = 0; s < segments.size(); ++s)
    if (segments[s].size() >= 3)
      fit[s] = fit_plane(moments_of(mesh, segments[s]), mean_normal(g, segments[s]));
  for (int ring = 0; ring < 2; ++ring) {
    std::vector<std::pair<int, int>> joins;
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
      if (label[v] >= 0) continue;
      double best = 0.5 * o.fit_distance;
      int pick = -1;
      for (int k = g.offsets[v]; k < g.offsets[v + 1]; ++k) {
        const int s = label[size_t(g.neighbours[size_t(k)])];
        if (s < 0 || segments[size_t(s)].size() < 3) continue;
        const double d = plane_distance(fit[size_t(s)], mesh.vertices[v]);
        if (d <= best) best = d, pick = s;
      }
      if (pick >= 0) joins.emplace_back(int(v), pick);
    }
    for (const auto& [v, s] : joins) label[size_t(v)] = s, segments[size_t(s)].push_back(v);
  }
}

}  // namespace

void collect_plane_members(const PlyMesh& mesh, const std::vector<int>& vertex_plane,
                           std::vector<MeshPlane>& planes) {
  if (vertex_plane.size() != mesh.vertices.size())
    throw Error("plane labels: " + std::to_string(vertex_plane.size()) + " labels for " +
                std::to_string(mesh.vertices.size()) + " vertices");
  for (auto& p : planes) p.vertices.clear(), p.area = 0;
  for (size_t v = 0; v < vertex_plane.size(); ++v) {
    const int l = vertex_plane[v];
    if (l < -1 || l >= int(planes.size()))
      throw Error("plane labels: vertex " + std::to_string(v) + " has label " + std::to_string(l));
    if (l >= 0) planes[size_t(l)].vertices.push_back(int(v));
  }
  for (const auto& f : mesh.faces) {
    const int l = vertex_plane[size_t(f[0])];
    if (l < 0 || vertex_plane[size_t(f[1])] != l || vertex_plane[size_t(f[2])] != l) continue;
    planes[size_t(l)].area += 0.5 * (mesh.vertices[size_t(f[1])] - mesh.vertices[size_t(f[0])])
                                        .cross(mesh.vertices[size_t(f[2])] - mesh.vertices[size_t(f[0])])
                                        .norm();
  }
}

PlaneSegmentation segment_planes(const PlyMesh& mesh, const PlaneSegmentationOptions& o,
                                 const std::function<void(const std::string&)>& progress) {
  if (!(o.fit_distance > 0) || !(o.grow_angle_deg > 0) || !(o.merge_angle_deg >= 0) || !(o.min_area >= 0))
    throw Error("plane segmentation: fit distance and angles must be > 0, the minimum area >= 0");
  auto stage = [&](const std::string& s) {
    if (progress) progress(s);
  };
  const MeshGraph g = build_mesh_graph(mesh);
  std::vector<int> label(mesh.vertices.size(), -1);
  stage("region growing");
  std::vector<std::vector<int>> segments = grow_regions(mesh, g, o, label);
  stage("RANSAC refits of " + std::to_string(segments.size()) + " regions");
  SplitMix64 rng(o.seed);
  for (size_t s = 0; s < segments.size(); ++s) {
    std::vector<int> in = ransac_refit(mesh, g, segments[s], o, rng);
    for (int v : segments[s]) label[size_t(v)] = -1;
    for (int v : in) label[size_t(v)] = int(s);
    segments[s] = std::move(in);
  }
  // Regions under the area minimum are dissolved before merging: a thin strip of bent normals along a
  // small step or a rounded edge would otherwise keep the two sides apart. Then the fringe, so
  // segments separated only by a rounded edge become neighbours.
  {
    std::vector<MeshPlane> grown(segments.size());
    collect_plane_members(mesh, label, grown);
    for (size_t s = 0; s < segments.size(); ++s)
      if (grown[s].area < o.min_area) {
        for (int v : segments[s]) label[size_t(v)] = -1;
        segments[s].clear();
      }
  }
  absorb_fringe(mesh, g, o, segments, label);
  stage("merging neighbouring coplanar segments");
  merge_segments(mesh, g, o, segments, label);

  absorb_fringe(mesh, g, o, segments, label);

  // Stage 5: keep segments with enough area and vertices, largest first.
  std::vector<MeshPlane> all(segments.size());
  collect_plane_members(mesh, label, all);
  std::vector<int> keep;
  for (size_t s = 0; s < all.size(); ++s)
    if (all[s].vertices.size() >= std::max<size_t>(o.min_vertices, 3) && all[s].area >= o.min_area)
      keep.push_back(int(s));
  std::stable_sort(keep.begin(), keep.end(),
                   [&](int a, int b) { return all[size_t(a)].area > all[size_t(b)].area; });
  std::vector<int> new_index(all.size(), -1);
  PlaneSegmentation out;
  for (size_t i = 0; i < keep.size(); ++i) new_index[size_t(keep[i])] = int(i);
  out.vertex_plane.resize(label.size());
  for (size_t v = 0; v < label.size(); ++v)
    out.vertex_plane[v] = label[v] < 0 ? -1 : new_index[size_t(label[v])];
  out.planes.resize(keep.size());
  collect_plane_members(mesh, out.vertex_plane, out.planes);
  for (auto& p : out.planes) p.plane = fit_plane(moments_of(mesh, p.vertices), mean_normal(g, p.vertices));
  stage(std::to_string(out.planes.size()) + " planes");
  return out;
}

}  // namespace uniplane::host
