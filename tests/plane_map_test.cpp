// The global plane map (host/tracking/plane_map.h) over three synthetic fragments: a floor tracked across
// all three keeps its id and its fit is exactly the fit of its detections' union; a wall seen once is kept
// (and its track query stops after max_track_age); a table from a learned query gets a new id; a learned
// duplicate of the floor merges by geometry (or not, with the option off); bad updates are refused; the
// export writes .ply / planes.json / .glb that read back with the same planes and ids.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <set>

#include "engine/nn/rng.h"
#include "engine/util/error.h"
#include "host/export/glb_writer.h"
#include "host/export/gltf.h"
#include "host/export/planes_json.h"
#include "host/export/ply_mesh.h"
#include "host/export/ply_reader.h"
#include "host/export/ply_writer.h"
#include "host/planes/plane_boundary.h"
#include "host/planes/polygon_triangulation.h"
#include "host/tracking/plane_map.h"
#include "tests/support/synthetic_mask_planes.h"
#include "tests/support/temp_dir.h"

namespace uniplane {
namespace {

using Eigen::Vector3d;

test::SyntheticPlane patch(Vector3d n, double d, Vector3d centre, Vector3d u, double hu, double hv) {
  test::SyntheticPlane p;
  p.normal = n.normalized();
  p.offset = d;
  p.centre = centre - (p.normal.dot(centre) + d) * p.normal;
  p.u_axis = u;
  p.half_u = hu;
  p.half_v = hv;
  return p;
}

const Vector3d kFloorN(0, 0, 1), kWallN(0, -1, 0);
constexpr double kFloorD = -0.013, kWallD = 2.21, kTableD = -0.737;

test::SyntheticPlane floor_patch(double cx, double cy, double half) {
  return patch(kFloorN, kFloorD, {cx, cy, 0}, {1, 0, 0}, half, half);
}

struct Fragment {
  test::SyntheticMaskFragment synth;
  host::FragmentPlanes planes;
};

// `tracks`: per synthetic plane the track id of its query (−1 learned).
Fragment detect(const std::vector<test::SyntheticPlane>& planes, const std::vector<int>& tracks,
                uint64_t seed, double noise_scale = 1.0) {
  test::SyntheticMaskOptions o;
  o.seed = seed;
  o.normal_noise *= noise_scale;
  o.offset_noise_m *= noise_scale;
  Fragment f{test::make_synthetic_mask_fragment(planes, o), {}};
  f.synth.input.track_ids = tracks;
  f.planes = host::planes_from_masks(f.synth.input);
  return f;
}

// Fragment 0: floor A + wall (learned). 1: floor B tracking id 0, table (learned). 2: floor C tracking
// id 0 and a learned duplicate D inside floor A's area.
std::vector<Fragment> three_fragments(double noise_scale = 1.0) {
  std::vector<Fragment> f;
  f.push_back(
      detect({floor_patch(1.0, 1.0, 0.8), patch(kWallN, kWallD, {1.0, 2.21, 1.0}, {1, 0, 0}, 0.9, 0.7)},
             {-1, -1}, 1, noise_scale));
  f.push_back(
      detect({floor_patch(1.6, 1.0, 0.8), patch(kFloorN, kTableD, {1.5, 0.6, 0.737}, {1, 0, 0}, 0.4, 0.3)},
             {0, -1}, 2, noise_scale));
  f.push_back(detect({floor_patch(2.2, 1.2, 0.8), floor_patch(1.2, 0.9, 0.35)}, {0, -1}, 3, noise_scale));
  return f;
}

std::set<host::VoxelCell> cells_of(const host::PlaneMap& map, const host::MaskPlane& p) {
  std::set<host::VoxelCell> s;
  for (const auto& x : p.voxel_positions) s.insert(map.cell_of(x));
  return s;
}

TEST(PlaneMap, TracksMergesAndKeepsPlanesOverThreeFragments) {
  const auto frags = three_fragments();
  for (const auto& f : frags) ASSERT_EQ(f.planes.planes.size(), 2u);
  host::PlaneMapOptions o;
  o.max_track_age = 1;
  host::PlaneMap map(o);

  auto u0 = map.update(0, frags[0].planes.planes);
  EXPECT_EQ(u0.ids, (std::vector<int>{0, 1}));
  EXPECT_EQ(u0.match, (std::vector<host::PlaneMatch>{host::PlaneMatch::created, host::PlaneMatch::created}));
  auto q = map.track_queries();
  ASSERT_EQ(q.size(), 2u);
  EXPECT_EQ(q[1].embedding, frags[0].planes.planes[1].embedding);

  auto u1 = map.update(1, frags[1].planes.planes);
  EXPECT_EQ(u1.ids, (std::vector<int>{0, 2}));
  EXPECT_EQ(u1.match[0], host::PlaneMatch::tracked);
  EXPECT_EQ(u1.match[1], host::PlaneMatch::created);  // the table over the floor: parallel, 0.72 m away
  q = map.track_queries();  // the wall (last seen 0) has aged out with max_track_age = 1
  ASSERT_EQ(q.size(), 2u);
  EXPECT_EQ(q[0].id, 0);
  EXPECT_EQ(q[1].id, 2);

  auto u2 = map.update(2, frags[2].planes.planes);
  EXPECT_EQ(u2.ids, (std::vector<int>{0, 0}));
  EXPECT_EQ(u2.match[1], host::PlaneMatch::geometric);

  ASSERT_EQ(map.planes().size(), 3u);
  const host::MapPlane& floor = *map.find(0);
  const host::MapPlane& wall = *map.find(1);
  const host::MapPlane& table = *map.find(2);
  // The wall is kept though unseen in fragments 1 and 2.
  EXPECT_EQ(wall.first_fragment, 0);
  EXPECT_EQ(wall.last_fragment, 0);
  EXPECT_EQ(wall.fragments, std::vector<int>{0});
  EXPECT_LT(test::angle_deg(wall.normal, kWallN), 2.0);
  EXPECT_EQ(table.fragments, std::vector<int>{1});
  EXPECT_NEAR(table.offset, kTableD, 0.02);
  EXPECT_EQ(floor.first_fragment, 0);
  EXPECT_EQ(floor.last_fragment, 2);
  EXPECT_EQ(floor.fragments, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(floor.detections, 4);

  // The floor's fit is exactly the fit of the union of its four detections.
  host::PlaneFitStats sum;
  std::set<host::VoxelCell> cells;
  size_t cell_total = 0;
  const host::MaskPlane* dets[] = {&frags[0].planes.planes[0], &frags[1].planes.planes[0],
                                   &frags[2].planes.planes[0], &frags[2].planes.planes[1]};
  double score_sum = 0;
  for (const auto* d : dets) {
    sum.merge(d->fit);
    const auto c = cells_of(map, *d);
    cells.insert(c.begin(), c.end());
    cell_total += c.size();
    score_sum += d->score;
  }
  const auto want = host::fit_plane(sum, floor.normal, "test");
  EXPECT_LT((floor.normal - want.normal).norm(), 1e-12);
  EXPECT_NEAR(floor.offset, want.offset, 1e-12);
  EXPECT_NEAR(floor.fit.point_weight, sum.point_weight, 1e-9);
  EXPECT_NEAR(floor.score, score_sum / 4, 1e-12);
  // Voxels: deduplicated on the grid (the patches overlap).
  EXPECT_EQ(floor.voxels.size(), cells.size());
  EXPECT_LT(cells.size(), cell_total);
  EXPECT_TRUE(std::equal(floor.voxels.begin(), floor.voxels.end(), cells.begin(), cells.end()));
  EXPECT_LT(test::angle_deg(floor.normal, kFloorN), 2.0);
  EXPECT_NEAR(floor.offset, kFloorD, 0.02);
  EXPECT_NEAR(floor.normal.dot(floor.center) + floor.offset, 0.0, 1e-9);
  // Its embedding: the best-scoring detection of its last fragment.
  const auto& best = frags[2].planes.planes[0].score >= frags[2].planes.planes[1].score
                         ? frags[2].planes.planes[0]
                         : frags[2].planes.planes[1];
  EXPECT_EQ(floor.embedding, best.embedding);
}

TEST(PlaneMap, MergedFitImprovesOnSingleFragments) {
  // Noisy predictions so each fragment's fit has a visible error; the merged fit averages them.
  const auto frags = three_fragments(/*noise_scale=*/8.0);
  host::PlaneMap map;
  double single_deg = 0, single_m = 0;
  for (int i = 0; i < 3; ++i) {
    map.update(i, frags[size_t(i)].planes.planes);
    const auto& d = frags[size_t(i)].planes.planes[0];
    single_deg += test::angle_deg(d.normal, kFloorN) / 3;
    single_m += std::abs(d.offset - kFloorD) / 3;
  }
  const auto& floor = *map.find(0);
  EXPECT_LT(test::angle_deg(floor.normal, kFloorN), single_deg);
  EXPECT_LT(std::abs(floor.offset - kFloorD), single_m + 1e-4);
}

TEST(PlaneMap, GeometricMergeIsAnOption) {
  const auto frags = three_fragments();
  host::PlaneMapOptions o;
  o.geometric_merge = false;
  host::PlaneMap map(o);
  for (int i = 0; i < 3; ++i) map.update(i, frags[size_t(i)].planes.planes);
  ASSERT_EQ(map.planes().size(), 4u);
  EXPECT_EQ(map.find(3)->fragments, std::vector<int>{2});
  // Default max_track_age 2: after fragment 2 the wall (last seen 0) is out, the rest are in.
  std::vector<int> ids;
  for (const auto& t : map.track_queries()) ids.push_back(t.id);
  EXPECT_EQ(ids, (std::vector<int>{0, 2, 3}));

  // A coplanar patch beside the first (no shared cells) is a different plane: angle and distance pass,
  // the overlap decides.
  host::PlaneMap strict;
  const auto a = detect({floor_patch(1.0, 1.0, 0.6)}, {-1}, 5);
  const auto b = detect({floor_patch(2.4, 1.0, 0.6)}, {-1}, 6);
  strict.update(0, a.planes.planes);
  EXPECT_EQ(strict.update(1, b.planes.planes).match[0], host::PlaneMatch::created);
}

TEST(PlaneMap, FitStatisticsMergeExactly) {
  // Two-pass reference on the union against the one-pass sums merged from three parts.
  nn::Rng rng(7);
  std::vector<Vector3d> q, a;
  std::vector<double> u, v, lambda;
  for (int i = 0; i < 61; ++i) {
    q.emplace_back(rng.uniform(-1, 1) + 5, rng.uniform(-1, 1) - 3, 0.1 * rng.normal() + 2);
    a.push_back(Vector3d(0.2 * rng.normal(), 0.2 * rng.normal(), 1).normalized() * rng.uniform(0.5, 2));
    u.push_back(rng.uniform(0.1, 1));
    v.push_back(rng.uniform(0.1, 1));
    lambda.push_back(i < 20 ? 0.01 : (i < 40 ? 0.002 : 0.03));
  }
  host::PlaneFitStats parts[3];
  for (int i = 0; i < 61; ++i) {
    parts[i / 21].add_point(q[size_t(i)], u[size_t(i)]);
    parts[i / 21].add_normal(a[size_t(i)], v[size_t(i)], lambda[size_t(i)]);
  }
  host::PlaneFitStats merged = parts[0];
  merged.merge(parts[1]);
  merged.merge(parts[2]);
  double w = 0;
  Vector3d mean = Vector3d::Zero();
  for (size_t i = 0; i < q.size(); ++i) {
    w += u[i];
    mean += u[i] * q[i];
  }
  mean /= w;
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < q.size(); ++i) {
    c += u[i] * (q[i] - mean) * (q[i] - mean).transpose();
    const Vector3d an = a[i].normalized();
    c += lambda[i] * v[i] * (Eigen::Matrix3d::Identity() - an * an.transpose());
  }
  const Vector3d n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c).eigenvectors().col(0);
  const auto fit = host::fit_plane(merged, Vector3d::UnitZ(), "test");
  EXPECT_LT((fit.normal - (n.z() >= 0 ? n : Vector3d(-n))).norm(), 1e-10);
  EXPECT_NEAR(fit.offset, -fit.normal.dot(mean), 1e-10);
  EXPECT_THROW(host::fit_plane(host::PlaneFitStats{}, Vector3d::UnitZ(), "empty"), Error);
}

std::string error_of(host::PlaneMap& map, int fragment, const std::vector<host::MaskPlane>& planes) {
  try {
    map.update(fragment, planes);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(PlaneMap, BadUpdatesAreRefusedAndChangeNothing) {
  const auto f = detect({floor_patch(1.0, 1.0, 0.5)}, {-1}, 9);
  host::PlaneMap map;
  map.update(3, f.planes.planes);
  auto tracked = f.planes.planes;
  tracked[0].track_id = 9;
  EXPECT_NE(error_of(map, 4, tracked).find("tracks id 9, which is not in the map"), std::string::npos);
  EXPECT_NE(error_of(map, 3, f.planes.planes).find("fragment indices must increase"), std::string::npos);
  auto empty = f.planes.planes;
  empty[0].voxel_positions.clear();
  EXPECT_NE(error_of(map, 5, empty).find("has no voxel positions"), std::string::npos);
  EXPECT_EQ(map.planes().size(), 1u);
  EXPECT_EQ(map.last_fragment(), 3);
  EXPECT_TRUE(map.update(6, {}).ids.empty());
  EXPECT_TRUE(map.track_queries().empty());  // the floor (fragment 3) is 3 fragments old
  EXPECT_THROW(host::PlaneMap(host::PlaneMapOptions{.max_track_age = 0}), Error);
}

TEST(PlaneMap, ConvexBoundaryOfProjectedPoints) {
  // A 3 x 2 grid of points 1 cm off the plane z = 1 plus interior points: the hull is the rectangle.
  std::vector<Vector3d> pts;
  for (int i = 0; i <= 3; ++i)
    for (int j = 0; j <= 2; ++j) pts.emplace_back(i, j, 1.0 + 0.01 * ((i + j) % 2));
  const auto loop = host::convex_boundary(Vector3d::UnitZ(), -1.0, pts);
  ASSERT_EQ(loop.size(), 4u);
  double area = 0;
  for (size_t i = 0; i < loop.size(); ++i) {
    EXPECT_NEAR(loop[i].z(), 1.0, 1e-12);
    const auto &p = loop[i], &r = loop[(i + 1) % loop.size()];
    area += 0.5 * (p.x() * r.y() - p.y() * r.x());
  }
  EXPECT_NEAR(area, 6.0, 1e-12);  // counter-clockwise seen from +z
  EXPECT_TRUE(host::convex_boundary(Vector3d::UnitZ(), 0, {{0, 0, 0}, {1, 1, 0}, {2, 2, 0}}).empty());
}

double loop_area(const std::vector<Vector3d>& loop) {  // in the xy plane, counter-clockwise positive
  double area = 0;
  for (size_t i = 0; i < loop.size(); ++i) {
    const auto &p = loop[i], &r = loop[(i + 1) % loop.size()];
    area += 0.5 * (p.x() * r.y() - p.y() * r.x());
  }
  return area;
}

TEST(PlaneMap, VoxelOutlineFollowsConcavePlanes) {
  // An L of 4 cm samples on z = 0.5 (a 1.2 x 0.4 bar and a 0.4 x 0.8 leg), with one sample missing inside
  // and a stray sample far away: the outline is the L grown by half a cell, the hull is far larger.
  const double cell = 0.04;
  std::vector<Vector3d> pts;
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j)
      if ((j < 10 || i < 10) && !(i == 4 && j == 5)) pts.emplace_back(cell * i, cell * j, 0.5);
  pts.emplace_back(3.0, 3.0, 0.5);
  const Vector3d n = Vector3d::UnitZ();
  const auto outline = host::outline_boundary(n, -0.5, pts, cell);
  const auto hull = host::convex_boundary(n, -0.5, pts);
  ASSERT_EQ(outline.size(), 6u);  // the L's six corners
  const double want = (30 * 10 + 10 * 20) * cell * cell;
  EXPECT_NEAR(loop_area(outline), want, 1e-9);  // ccw, cells of the samples centred on them
  EXPECT_GT(loop_area(hull), 2 * want);
  for (const auto& x : outline) EXPECT_NEAR(x.z(), 0.5, 1e-12);
  // It triangulates as a plane polygon and exports.
  host::Plane p;
  p.id = 0;
  p.normal = n;
  p.offset = -0.5;
  p.polygons = {outline};
  host::mesh_from_polygons(p);
  EXPECT_NEAR(p.area(), want, 1e-9);
  // Random blobs with holes, notches and diagonal contacts: always one loop that triangulates, inside
  // the hull grown by half a cell.
  nn::Rng rng(21);
  for (int trial = 0; trial < 25; ++trial) {
    std::vector<Vector3d> blob;
    for (int i = 0; i < 16; ++i)
      for (int j = 0; j < 16; ++j)
        if (rng.uniform() < 0.55) blob.emplace_back(cell * i, cell * j, 0.5);
    if (blob.size() < 3) continue;
    host::Plane q = p;
    q.polygons = {host::outline_boundary(n, -0.5, blob, cell)};
    q.vertices.clear();
    q.faces.clear();
    ASSERT_GE(q.polygons[0].size(), 4u) << trial;
    EXPECT_NO_THROW(host::mesh_from_polygons(q)) << trial;
    EXPECT_GT(q.area(), 0.0);
    EXPECT_LE(q.area(), 17 * 17 * cell * cell + 1e-9) << trial;
  }
  EXPECT_TRUE(host::outline_boundary(n, 0, {}, cell).empty());
}

TEST(PlaneMap, ExportWritesFilesThatReadBackWithTheSameIds) {
  const auto frags = three_fragments();
  host::PlaneMap map;
  for (int i = 0; i < 3; ++i) map.update(i, frags[size_t(i)].planes.planes);
  std::vector<int> left_out;
  const host::PlaneSet set = map.to_plane_set({}, &left_out);
  EXPECT_TRUE(left_out.empty());
  ASSERT_EQ(set.planes.size(), map.planes().size());
  std::vector<int> ids;
  for (const auto& p : set.planes) {
    ids.push_back(p.id);
    ASSERT_EQ(p.polygons.size(), 1u);
    EXPECT_GE(p.polygons[0].size(), 3u);
    EXPECT_FALSE(p.faces.empty());
    for (const auto& x : p.vertices) EXPECT_NEAR(p.normal.dot(x) + p.offset, 0.0, 1e-9);
  }
  EXPECT_EQ(ids, (std::vector<int>{0, 1, 2}));
  // The wall's outline covers its 1.8 m x 1.4 m patch (voxels are samples: within two voxels a side).
  EXPECT_GT(set.find(1)->area(), (1.8 - 0.16) * (1.4 - 0.16));
  EXPECT_LT(set.find(1)->area(), 1.8 * 1.4 + 1e-9);
  EXPECT_EQ(set.find(0)->fragments, (std::vector<int>{0, 1, 2}));
  // The voxel outline of the (rectangular) wall: about the hull's area plus half a voxel around.
  const host::PlaneSet outlined = map.to_plane_set({.boundary = host::PlaneBoundary::voxel_outline});
  ASSERT_EQ(outlined.planes.size(), set.planes.size());
  EXPECT_GT(outlined.find(1)->area(), set.find(1)->area());
  EXPECT_LT(outlined.find(1)->area(), (1.8 + 0.08) * (1.4 + 0.08));

  test::TempDir dir("plane-map-export");
  host::write_planes_json(dir / "planes.json", set);
  host::write_planarrecon_ply(dir / "planes_mesh.ply", set);
  host::write_glb(dir / "planes.glb", set);

  const host::PlaneSet json = host::read_planes_json(dir / "planes.json");
  ASSERT_EQ(json.planes.size(), set.planes.size());
  for (size_t i = 0; i < set.planes.size(); ++i) {
    EXPECT_EQ(json.planes[i].id, set.planes[i].id);
    EXPECT_LT((json.planes[i].normal - set.planes[i].normal).norm(), 1e-9);
    EXPECT_NEAR(json.planes[i].offset, set.planes[i].offset, 1e-9);
    EXPECT_EQ(json.planes[i].fragments, set.planes[i].fragments);
  }
  const host::PlyMesh mesh = host::read_ply(dir / "planes_mesh.ply");
  EXPECT_EQ(mesh.vertices.size(), set.total_vertices());
  EXPECT_EQ(mesh.faces.size(), set.total_faces());
  const auto vertex_ids = host::vertex_plane_ids(mesh, "planes_mesh.ply");
  EXPECT_EQ(std::set<int>(vertex_ids.begin(), vertex_ids.end()), std::set<int>(ids.begin(), ids.end()));
  const tinygltf::Model glb = host::load_glb(dir / "planes.glb");
  EXPECT_EQ(glb.meshes.size(), set.planes.size());
  std::set<int> glb_ids;
  for (const auto& n : glb.nodes)
    if (n.name.rfind("plane_", 0) == 0) glb_ids.insert(n.extras.Get("plane_id").GetNumberAsInt());
  EXPECT_EQ(glb_ids, std::set<int>(ids.begin(), ids.end()));

  // Written in another frame: every vertex moves rigidly and stays on its moved plane.
  host::PlaneMapExportOptions moved;
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(0.7, Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  moved.output_from_map.topLeftCorner<3, 3>() = rot;
  moved.output_from_map.topRightCorner<3, 1>() = Vector3d(1.5, -2.0, 0.25);
  const host::PlaneSet out = map.to_plane_set(moved);
  ASSERT_EQ(out.planes.size(), set.planes.size());
  for (size_t i = 0; i < set.planes.size(); ++i) {
    EXPECT_EQ(out.planes[i].id, set.planes[i].id);
    EXPECT_LT((out.planes[i].normal - rot * set.planes[i].normal).norm(), 1e-12);
    ASSERT_EQ(out.planes[i].vertices.size(), set.planes[i].vertices.size());
    for (size_t k = 0; k < out.planes[i].vertices.size(); ++k) {
      const Vector3d want = rot * set.planes[i].vertices[k] + Vector3d(1.5, -2.0, 0.25);
      EXPECT_LT((out.planes[i].vertices[k] - want).norm(), 1e-9);
      EXPECT_NEAR(out.planes[i].normal.dot(want) + out.planes[i].offset, 0.0, 1e-9);
    }
  }
  moved.output_from_map(0, 0) = 2.0;  // a scale is not rigid
  EXPECT_THROW(map.to_plane_set(moved), Error);

  // min_voxels above every plane's size: nothing exported, every id reported.
  left_out.clear();
  EXPECT_TRUE(map.to_plane_set({.min_voxels = 1'000'000}, &left_out).planes.empty());
  EXPECT_EQ(left_out, ids);
}

}  // namespace
}  // namespace uniplane
