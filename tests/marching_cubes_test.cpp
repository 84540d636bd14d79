// Marching cubes (host/gt): on analytic signed distances (a sphere and a torus: closed, consistently
// oriented 2-manifolds with the right Euler characteristic, vertices on the surface), and on a TSDF fused
// on the GPU (engine/ops/tsdf) from depth maps of a box room ray cast in the test: the mesh lies within
// 1 cm of the true surface everywhere (edges included) and covers it, and its vertex colours are the
// faces' paint.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "engine/ops/tsdf.h"
#include "engine/tensor.h"
#include "engine/vk/recorder.h"
#include "host/eval/point_sampling.h"
#include "host/gt/depth_fusion.h"
#include "host/gt/marching_cubes.h"
#include "tests/support/box_room.h"
#include "tests/support/room_scan.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using Eigen::Vector3d;

// A host volume sampling `sdf` (metres) / trunc, clamped to [-1, 1], everything observed (weight 1).
ops::TsdfHostVolume sampled_volume(const std::function<double(const Vector3d&)>& sdf, double voxel,
                                   std::array<int64_t, 3> dims, Vector3d origin, double trunc) {
  ops::TsdfHostVolume v;
  v.grid.origin = {origin.x(), origin.y(), origin.z()};
  v.grid.voxel_size = voxel;
  v.grid.dims = dims;
  v.truncation = trunc;
  v.tsdf.resize(size_t(v.grid.voxel_count()));
  v.weight.assign(v.tsdf.size(), 1.0f);
  for (int64_t k = 0; k < dims[2]; ++k)
    for (int64_t j = 0; j < dims[1]; ++j)
      for (int64_t i = 0; i < dims[0]; ++i) {
        const Vector3d p = origin + voxel * Vector3d(double(i), double(j), double(k));
        v.tsdf[size_t(v.index(i, j, k))] = float(std::clamp(sdf(p) / trunc, -1.0, 1.0));
      }
  return v;
}

struct Topology {
  size_t boundary_edges = 0, nonmanifold_edges = 0, misoriented_edges = 0;
  long euler = 0;
};

Topology topology(const host::PlyMesh& m) {
  std::map<std::pair<int, int>, int> directed;  // (from, to) -> count
  for (const auto& f : m.faces)
    for (int k = 0; k < 3; ++k) ++directed[{f[k], f[(k + 1) % 3]}];
  Topology t;
  size_t undirected = 0;
  for (const auto& [e, n] : directed) {
    const auto back = directed.find({e.second, e.first});
    const int m_back = back == directed.end() ? 0 : back->second;
    if (n > 1) ++t.misoriented_edges;  // the same directed edge twice: neighbours disagree on winding
    if (m_back == 0) ++t.boundary_edges;
    if (n + m_back > 2) ++t.nonmanifold_edges;
    if (e.first < e.second || m_back == 0) ++undirected;
  }
  t.euler = long(m.vertices.size()) - long(undirected) + long(m.faces.size());
  return t;
}

TEST(MarchingCubes, SphereIsClosedOrientedAndOnTheSurface) {
  const double r = 0.37, voxel = 0.05;
  const Vector3d c(0.013, -0.021, 0.007);  // off the grid so no corner is exactly 0
  auto sdf = [&](const Vector3d& p) { return (p - c).norm() - r; };
  const auto vol = sampled_volume(sdf, voxel, {21, 19, 23}, Vector3d(-0.5, -0.45, -0.55), 0.15);
  const host::PlyMesh mesh = host::marching_cubes(vol);
  ASSERT_GT(mesh.faces.size(), 500u);
  const Topology t = topology(mesh);
  EXPECT_EQ(t.boundary_edges, 0u);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.misoriented_edges, 0u);
  EXPECT_EQ(t.euler, 2);  // a sphere
  // Linear interpolation of a distance field: vertices within a small fraction of a voxel of the sphere.
  for (const auto& p : mesh.vertices) ASSERT_LT(std::abs(sdf(p)), 0.05 * voxel);
  // Normals point to positive tsdf (outwards), and the enclosed volume is 4/3 pi r^3 (divergence theorem).
  double volume = 0;
  size_t outward = 0;
  for (const auto& f : mesh.faces) {
    const Vector3d &a = mesh.vertices[size_t(f[0])], &b = mesh.vertices[size_t(f[1])],
                   &q = mesh.vertices[size_t(f[2])];
    volume += a.dot(b.cross(q)) / 6.0;
    outward += (b - a).cross(q - a).dot((a + b + q) / 3.0 - c) > 0;
  }
  EXPECT_EQ(outward, mesh.faces.size());
  EXPECT_NEAR(volume, 4.0 / 3.0 * M_PI * r * r * r, 0.02 * 4.0 / 3.0 * M_PI * r * r * r);
}

TEST(MarchingCubes, TorusHasGenusOne) {
  const double R = 0.3, r = 0.11, voxel = 0.03;
  auto sdf = [&](const Vector3d& p) {
    const double q = std::hypot(p.x(), p.y()) - R;
    return std::hypot(q, p.z()) - r;
  };
  const auto vol = sampled_volume(sdf, voxel, {31, 31, 13}, Vector3d(-0.4637, -0.4611, -0.1893), 0.1);
  const host::PlyMesh mesh = host::marching_cubes(vol);
  const Topology t = topology(mesh);
  EXPECT_EQ(t.boundary_edges, 0u);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.misoriented_edges, 0u);
  EXPECT_EQ(t.euler, 0);  // genus 1
}

TEST(MarchingCubes, UnobservedAndTruncatedCubesAreSkipped) {
  // A plane z = 0.1 seen from +z: behind it (z < 0.1 - trunc) never observed (weight 0, tsdf 1).
  const double voxel = 0.02, trunc = 0.06;
  auto vol = sampled_volume([](const Vector3d& p) { return p.z() - 0.1013; }, voxel, {9, 8, 20},
                            Vector3d(0, 0, 0), trunc);
  for (int64_t k = 0; k < 20; ++k)
    for (int64_t j = 0; j < 8; ++j)
      for (int64_t i = 0; i < 9; ++i)
        if (0.02 * double(k) < 0.1013 - trunc) {
          vol.weight[size_t(vol.index(i, j, k))] = 0;
          vol.tsdf[size_t(vol.index(i, j, k))] = 1;  // as TsdfVolume leaves never-updated voxels
        }
  const host::PlyMesh mesh = host::marching_cubes(vol);
  EXPECT_EQ(mesh.faces.size(), size_t(2 * 8 * 7));  // one flat sheet, no spurious sheet at the -1/+1 step
  for (const auto& p : mesh.vertices) EXPECT_NEAR(p.z(), 0.1013, 1e-6);
  // Every face's normal points to +z (positive tsdf, towards the camera).
  for (const auto& f : mesh.faces) {
    const Vector3d n = (mesh.vertices[size_t(f[1])] - mesh.vertices[size_t(f[0])])
                           .cross(mesh.vertices[size_t(f[2])] - mesh.vertices[size_t(f[0])]);
    EXPECT_GT(n.z(), 0);
  }
  // An observed jump from +1 straight to -1 (an occlusion edge: truncated free space next to a voxel
  // seen behind another surface) is no surface: skipped with the band rule, meshed without it.
  auto jump = vol;
  std::fill(jump.weight.begin(), jump.weight.end(), 1.0f);
  for (int64_t k = 0; k < 20; ++k)
    for (int64_t j = 0; j < 8; ++j)
      for (int64_t i = 0; i < 9; ++i) jump.tsdf[size_t(jump.index(i, j, k))] = k < 5 ? 1.0f : -1.0f;
  EXPECT_EQ(host::marching_cubes(jump).faces.size(), 0u);
  host::MarchingCubesOptions loose;
  loose.require_band = false;
  EXPECT_EQ(host::marching_cubes(jump, loose).faces.size(), size_t(2 * 8 * 7));
}

TEST(MarchingCubes, ExactBoxRoomDistanceIsMeshedWithin2mm) {
  // Marching cubes alone, on the box room's exact signed distance (positive in free space) sampled at
  // 2 cm: the error budget of the fused test below minus the fusion. Convex edges and corners are cut
  // by at most a fraction of a voxel here, so the fused test's larger error at edges is TSDF fusion's.
  const test::BoxRoom room = test::small_box_room();
  auto sdf = [&](const Vector3d& p) {
    const double d = test::distance_to_surface(room, p);
    bool free = (p.array() > 0).all() && (p.array() < room.size.array()).all();
    for (const auto& b : room.solids)
      free &= !((p.array() > b.lo.array()).all() && (p.array() < b.hi.array()).all());
    return free ? d : -d;
  };
  const double voxel = 0.02;
  const auto vol = sampled_volume(sdf, voxel, {91, 76, 66}, Vector3d(-0.1013, -0.1007, -0.0991), 0.08);
  const host::PlyMesh mesh = host::marching_cubes(vol);
  ASSERT_GT(mesh.faces.size(), 10000u);
  double worst = 0;
  for (const auto& p : mesh.vertices) worst = std::max(worst, test::distance_to_surface(room, p));
  EXPECT_LT(worst, 0.002);
  const Topology t = topology(mesh);
  EXPECT_EQ(t.boundary_edges, 0u);  // the room's inside and the box: closed surfaces
  EXPECT_EQ(t.misoriented_edges, 0u);
  RecordProperty("max_error_m", std::to_string(worst));
}

class MarchingCubesGpu : public test::VkTest {
 protected:
  // The box room fused on the GPU from its ray-cast depth (and, with colour, its painted faces) on the
  // defaults of `uniplane gt` (2 cm voxels, 8 cm truncation), with `options`' behind-surface rules.
  ops::TsdfHostVolume fuse_box_room(const test::BoxRoom& room, ops::TsdfOptions options) {
    ops::TsdfGrid grid;
    const double margin = 0.1;  // the walls' back sides must be inside the volume for a zero crossing
    grid.origin = {-margin, -margin, -margin};
    grid.voxel_size = kVoxel;
    for (int k = 0; k < 3; ++k)
      grid.dims[size_t(k)] = int64_t(std::ceil((room.size[k] + 2 * margin) / kVoxel)) + 1;
    ops::TsdfVolume volume(ctx(), grid, options);
    vk::Recorder rec(ctx());
    volume.reset(rec);
    const int width = 321, height = 241;
    Eigen::Matrix3d K;
    K << 220, 0, 160.3, 0, 220, 120.1, 0, 0, 1;
    std::vector<Tensor> images;  // alive until the recorder has run
    for (const auto& c2w : test::box_room_views(room)) {
      images.push_back(
          Tensor::from(ctx(), {height, width}, test::render_depth(room, K, c2w, width, height), "depth"));
      Tensor color;
      if (options.color) {
        const auto face = test::render_face_ids(room, K, c2w, width, height);
        std::vector<uint32_t> packed(face.size(), 0u);
        for (size_t i = 0; i < face.size(); ++i)
          if (face[i] >= 0) {
            const auto c = test::box_room_face_color(face[i]);
            packed[i] = uint32_t(c[0]) | uint32_t(c[1]) << 8 | uint32_t(c[2]) << 16;
          }
        color = Tensor::from(ctx(), {height, width}, packed, "color");
        images.push_back(color);
      }
      volume.integrate(rec, images[images.size() - (options.color ? 2 : 1)], test::tsdf_view(K, c2w), color);
    }
    rec.submit_and_wait();
    return volume.download();
  }
  static constexpr double kVoxel = 0.02, kTrunc = 0.08;
};

// Sorted distances of the mesh vertices to the true surface.
std::vector<double> vertex_errors(const test::BoxRoom& room, const host::PlyMesh& mesh) {
  std::vector<double> e;
  for (const auto& p : mesh.vertices) e.push_back(test::distance_to_surface(room, p));
  std::sort(e.begin(), e.end());
  return e;
}

TEST_F(MarchingCubesGpu, FusedBoxRoomMeshIsWithin1cmOfTheTruth) {
  const test::BoxRoom room = test::small_box_room();
  host::DepthFusionOptions gt;  // the defaults of `uniplane gt`
  ASSERT_EQ(gt.voxel_size, kVoxel);
  ASSERT_EQ(gt.truncation, kTrunc);
  gt.color = false;
  const host::PlyMesh mesh = host::marching_cubes(fuse_box_room(room, host::tsdf_options(gt)));
  ASSERT_GT(mesh.faces.size(), 1000u);

  // Accuracy over every vertex, the box's convex edges and corners included: measured 5.9 mm worst,
  // 1.6 mm 99th percentile, 0.2 mm mean.
  const std::vector<double> e = vertex_errors(room, mesh);
  const double p99 = e[e.size() * 99 / 100];
  double sum = 0;
  for (double x : e) sum += x;
  EXPECT_LT(e.back(), 0.01);
  EXPECT_LT(p99, 0.003);
  EXPECT_LT(sum / double(e.size()), 0.001);
  RecordProperty("max_error_m", std::to_string(e.back()));
  RecordProperty("p99_error_m", std::to_string(p99));

  // Why the behind-surface rules: with KinectFusion's symmetric truncation a voxel just past a convex
  // edge is "behind the box" (negative, within the band) in the views that look across the edge and
  // free in the others, and the average pushes the surface out by centimetres there (measured 34 mm).
  ops::TsdfOptions symmetric;
  symmetric.truncation = kTrunc;
  const std::vector<double> e_sym = vertex_errors(room, host::marching_cubes(fuse_box_room(room, symmetric)));
  EXPECT_GT(e_sym.back(), 0.02);
  RecordProperty("max_error_symmetric_m", std::to_string(e_sym.back()));

  // Completeness: points on the true planes have mesh within 1 cm (the few unseen corners and the
  // floor behind the box aside).
  std::vector<Vector3d> truth;
  const auto rects = test::scene_rects(room);
  for (size_t r = 0; r < rects.size(); ++r) {
    const auto& rect = rects[r];
    for (double a = 0.01; a < 1; a += 0.02)
      for (double b = 0.01; b < 1; b += 0.02) {
        Vector3d p = rect.lo;
        int axis = 0;
        for (int k = 0; k < 3; ++k)
          if (std::abs(rect.normal[k]) < 0.5) p[k] += (axis++ == 0 ? a : b) * (rect.hi[k] - rect.lo[k]);
        // The room's walls (the first 6 rects) include the floor under the box: not a visible surface.
        bool hidden = false;
        for (const auto& b : room.solids)
          hidden |= r < 6 && ((p - b.lo).array() >= -1e-9).all() && ((b.hi - p).array() >= -1e-9).all();
        if (!hidden) truth.push_back(p);
      }
  }
  const auto samples = host::sample_surface(mesh.vertices, mesh.faces, 200000, 3);
  const auto down = host::voxel_downsample(samples, 0.005);
  size_t covered = 0;
  // Brute force over a coarse hash would be faster; the set is small enough for a grid lookup.
  std::map<std::array<int, 3>, std::vector<Vector3d>> cells;
  for (const auto& q : down)
    cells[{int(std::floor(q.x() / 0.02)), int(std::floor(q.y() / 0.02)), int(std::floor(q.z() / 0.02))}]
        .push_back(q);
  for (const auto& p : truth) {
    bool hit = false;
    const std::array<int, 3> c{int(std::floor(p.x() / 0.02)), int(std::floor(p.y() / 0.02)),
                               int(std::floor(p.z() / 0.02))};
    for (int dx = -1; dx <= 1 && !hit; ++dx)
      for (int dy = -1; dy <= 1 && !hit; ++dy)
        for (int dz = -1; dz <= 1 && !hit; ++dz) {
          const auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == cells.end()) continue;
          for (const auto& q : it->second)
            if ((q - p).norm() < 0.01) {
              hit = true;
              break;
            }
        }
    covered += hit;
  }
  EXPECT_GT(double(covered) / double(truth.size()), 0.97) << covered << " of " << truth.size();
  RecordProperty("coverage", std::to_string(double(covered) / double(truth.size())));
}

// Colour fused with the same weights as the tsdf: every face of the box room is painted its own colour
// (test::box_room_face_color); the mesh vertices of a face, away from the other faces, come back with
// its paint (±2 levels), and the mean colour per face (off its edges) is within 4 levels of it.
TEST_F(MarchingCubesGpu, FusedBoxRoomColoursAreTheFacesPaint) {
  const test::BoxRoom room = test::small_box_room();
  const host::DepthFusionOptions gt;  // fuses colour by default
  ASSERT_TRUE(gt.color);
  const host::PlyMesh mesh = host::marching_cubes(fuse_box_room(room, host::tsdf_options(gt)));
  ASSERT_EQ(mesh.colors.size(), mesh.vertices.size());
  const auto rects = test::scene_rects(room);
  auto rect_distance = [&](const test::SceneRect& r, const Vector3d& p) {
    return (p - p.cwiseMax(r.lo).cwiseMin(r.hi)).norm();
  };
  size_t interior = 0, interior_exact = 0;
  int interior_worst = 0;
  std::vector<Eigen::Vector3d> sum(rects.size(), Eigen::Vector3d::Zero());
  std::vector<size_t> count(rects.size(), 0);
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vector3d& p = mesh.vertices[v];
    std::vector<std::pair<double, size_t>> d;
    for (size_t r = 0; r < rects.size(); ++r) d.emplace_back(rect_distance(rects[r], p), r);
    std::sort(d.begin(), d.end());
    const size_t r = d[0].second;
    const auto want = test::box_room_face_color(int(r));
    int err = 0;
    for (int c = 0; c < 3; ++c)
      err = std::max(err, std::abs(int(mesh.colors[v][size_t(c)]) - int(want[size_t(c)])));
    if (d[1].first > 2 * kVoxel) {  // the face's mean: its vertices off its edges
      for (int c = 0; c < 3; ++c) sum[r][c] += mesh.colors[v][size_t(c)];
      ++count[r];
    }
    // Away from the other faces (farther than the truncation), nothing else is ever in a voxel's view.
    if (d[1].first > kTrunc + kVoxel) {
      ++interior;
      interior_exact += err <= 2;  // linear interpolation between two voxels' rounded averages
      interior_worst = std::max(interior_worst, err);
    }
  }
  ASSERT_GT(interior, mesh.vertices.size() / 2);
  EXPECT_EQ(interior_exact, interior) << "worst channel error " << interior_worst;
  double worst_mean = 0;
  for (size_t r = 0; r < rects.size(); ++r) {
    ASSERT_GT(count[r], 100u) << "face " << r;
    const auto want = test::box_room_face_color(int(r));
    for (int c = 0; c < 3; ++c) {
      const double m = sum[r][c] / double(count[r]);
      worst_mean = std::max(worst_mean, std::abs(m - want[size_t(c)]));
    }
  }
  // Within a few centimetres of an edge a voxel also sees the neighbouring face's paint (those vertices
  // are left out of the mean); measured 2 levels worst.
  EXPECT_LT(worst_mean, 4.0);
  RecordProperty("interior_vertices", std::to_string(interior));
  RecordProperty("worst_face_mean_error", std::to_string(worst_mean));
}

}  // namespace
}  // namespace uniplane
