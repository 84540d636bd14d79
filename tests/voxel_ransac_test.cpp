// Sequential RANSAC on a voxel cloud (host/gt/voxel_cloud.h, the point-cloud entry of
// host/gt/sequential_ransac.h): a room corner (floor and two walls) of 4 cm cells added twice from two
// "fragments" counts each cell once, gets normals pointing into the room, and splits into its three planes;
// two parallel floors 0.5 m apart but not connected are two planes; a broken graph is an Error.
#include <gtest/gtest.h>

#include <set>

#include "engine/util/error.h"
#include "host/gt/sequential_ransac.h"
#include "host/gt/voxel_cloud.h"

namespace uniplane {
namespace {

constexpr double kVoxel = 0.04;

// Floor z = 0 (n cells square), wall x = 0 and wall y = 0 (n wide, h high), as cell positions.
std::vector<Eigen::Vector3d> corner_cells(const Eigen::Vector3d& origin, int n, int h) {
  std::set<std::array<int, 3>> cells;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) cells.insert({i, j, 0});
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < h; ++k) cells.insert({0, i, k}), cells.insert({i, 0, k});
  std::vector<Eigen::Vector3d> out;
  for (const auto& c : cells) out.push_back(origin + kVoxel * Eigen::Vector3d(c[0], c[1], c[2]));
  return out;
}

TEST(VoxelRansac, RoomCornerGivesItsThreePlanes) {
  const Eigen::Vector3d origin(0.02, -0.6, 0.1);
  const std::vector<Eigen::Vector3d> cells = corner_cells(origin, 30, 25);
  host::WorldVoxels voxels(kVoxel, origin);
  const Eigen::Vector3d inside = origin + Eigen::Vector3d(0.8, 0.8, 0.6);
  for (const auto& p : cells) voxels.add(p + Eigen::Vector3d(0.004, -0.003, 0.002), inside);  // fragment 1
  for (const auto& p : cells) voxels.add(p, inside + Eigen::Vector3d(0.2, 0, 0));             // fragment 2
  ASSERT_EQ(voxels.size(), cells.size());  // each cell once
  EXPECT_LT((voxels.viewpoint(0) - (inside + Eigen::Vector3d(0.1, 0, 0))).norm(), 1e-12);
  EXPECT_EQ(voxels.index(Eigen::Vector3i(100, 100, 100)), -1);

  const host::PointGraph g = host::voxel_point_graph(voxels);
  ASSERT_EQ(g.points.size(), cells.size());
  // A floor cell away from the walls: normal +z, into the room; its graph neighbours are within 2 cells.
  const int floor_cell = voxels.index(Eigen::Vector3i(15, 15, 0));
  ASSERT_GE(floor_cell, 0);
  EXPECT_GT(g.normals[size_t(floor_cell)].z(), 0.999);
  for (int k = g.offsets[size_t(floor_cell)]; k < g.offsets[size_t(floor_cell) + 1]; ++k)
    EXPECT_LE(
        (g.points[size_t(g.neighbours[size_t(k)])] - g.points[size_t(floor_cell)]).cwiseAbs().maxCoeff(),
        2 * kVoxel + 1e-9);
  EXPECT_EQ(g.offsets[size_t(floor_cell) + 1] - g.offsets[size_t(floor_cell)],
            24);  // a 5x5 patch less itself
  const int wall_cell = voxels.index(Eigen::Vector3i(0, 15, 12));
  EXPECT_GT(g.normals[size_t(wall_cell)].x(), 0.999);

  host::SequentialRansacOptions o;
  o.distance = 0.05;
  o.min_proposal_vertices = 100;
  o.iterations = 200;
  const host::PlaneSegmentation seg = host::sequential_ransac(g, o);
  ASSERT_EQ(seg.planes.size(), 3u);
  std::set<int> axes;
  for (const host::MeshPlane& p : seg.planes) {
    int axis = 0;
    p.plane.normal.cwiseAbs().maxCoeff(&axis);
    axes.insert(axis);
    EXPECT_GT(std::abs(p.plane.normal[axis]), 0.999);
    EXPECT_GT(p.plane.normal[axis], 0);  // into the room
    EXPECT_NEAR(-p.plane.offset / p.plane.normal[axis], origin[axis], 0.005);
    EXPECT_GT(p.vertices.size(), 500u);
    for (int v : p.vertices) EXPECT_EQ(seg.vertex_plane[size_t(v)], int(&p - seg.planes.data()));
  }
  EXPECT_EQ(axes.size(), 3u);
}

TEST(VoxelRansac, DisconnectedPartsAreSeparatePlanes) {
  host::WorldVoxels voxels(kVoxel, Eigen::Vector3d::Zero());
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) {
      voxels.add(kVoxel * Eigen::Vector3d(i, j, 0), Eigen::Vector3d(0.4, 0.4, 1));
      voxels.add(kVoxel * Eigen::Vector3d(i + 40, j, 3),
                 Eigen::Vector3d(2.0, 0.4, 1));  // 1.6 m away, 12 cm up
    }
  host::SequentialRansacOptions o;
  o.distance = 0.25;  // one plane would hold both; the graph keeps them apart
  o.min_proposal_vertices = 100;
  const host::PlaneSegmentation seg = host::sequential_ransac(host::voxel_point_graph(voxels), o);
  ASSERT_EQ(seg.planes.size(), 2u);
  EXPECT_EQ(seg.planes[0].vertices.size(), 400u);
  EXPECT_EQ(seg.planes[1].vertices.size(), 400u);
}

TEST(VoxelRansac, BadInputIsAnError) {
  host::PointGraph g;
  g.points = {{0, 0, 0}, {1, 0, 0}};
  g.normals = {{0, 0, 1}};
  g.offsets = {0, 0, 0};
  EXPECT_THROW(host::sequential_ransac(g, {}), Error);
  g.normals.push_back({0, 0, 1});
  g.offsets = {0, 1, 1};
  g.neighbours = {5};
  EXPECT_THROW(host::sequential_ransac(g, {}), Error);
  EXPECT_THROW(host::WorldVoxels(0, Eigen::Vector3d::Zero()), Error);
  host::WorldVoxels far(kVoxel, Eigen::Vector3d::Zero());
  EXPECT_THROW(far.add(Eigen::Vector3d(1e6, 0, 0), Eigen::Vector3d::Zero()), Error);
}

}  // namespace
}  // namespace uniplane
