// The depth-based baseline of PlanarRecon's tables (tools/seq_ransac/run_seq_RANSAC_mesh.py, research/
// planarrecon.md §6): sequential RANSAC on a reconstructed mesh. Each round proposes planes from a
// vertex and its normal, scores them on the remaining vertices (within `distance` of the plane and with
// the normal within `normal_angle_deg`), keeps the best proposal's largest mesh-connected inlier set
// (PlanarRecon connects through the TSDF with a max-pool of kernel 5; we use the mesh's edges), refits
// it by least squares and removes it; it stops when the best set has fewer than `min_proposal_vertices`.
// The same rounds run on a point cloud with normals and a neighbour graph (PointGraph), for predicted
// voxels (host/gt/voxel_cloud.h).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "host/export/ply_mesh.h"
#include "host/gt/plane_segmentation.h"

namespace uniplane::host {

struct SequentialRansacOptions {
  int iterations = 1000;
  double normal_angle_deg = 30;
  double distance = 0.25;  // m, PlanarRecon's value for predicted meshes
  size_t min_proposal_vertices = 200;
  size_t min_plane_vertices = 4;
  size_t max_planes = 200;
  size_t score_sample = 20000;  // proposals are scored on at most this many remaining vertices
  uint64_t seed = 0;
};

// Planes ordered as found; vertex_plane -1 for vertices in no plane. Throws Error for bad options.
PlaneSegmentation sequential_ransac(const PlyMesh& mesh, const SequentialRansacOptions& options);

// A point cloud as the rounds need it: unit normals (zero for a point that cannot seed or join a plane)
// and the neighbour graph the connected parts are taken in (CSR, symmetric).
struct PointGraph {
  std::vector<Eigen::Vector3d> points, normals;
  std::vector<int> offsets{0};  // neighbours of v: neighbours[offsets[v] .. offsets[v+1])
  std::vector<int> neighbours;
};

// The same rounds on a point cloud (vertex_plane indexes the points; MeshPlane::area stays 0). Throws
// Error for bad options or an inconsistent graph.
PlaneSegmentation sequential_ransac(const PointGraph& cloud, const SequentialRansacOptions& options);

}  // namespace uniplane::host
