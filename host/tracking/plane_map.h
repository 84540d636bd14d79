// The global plane map of a video (UniPlane §3.3, TrackFormer-style tracking on the host side): every
// plane detected so far under a stable id, with its voxels on the world voxel grid, a running (n, d)
// fit, its latest query embedding and when it was seen. The plane decoder's output embeddings of the
// planes seen recently are fed back as tracking queries of the next fragment (track_queries()); a plane
// a tracking query detects again merges into that query's id; planes from learned queries get new ids,
// unless the optional geometric safety net finds them to be an existing plane.
//
// Fit: each detection brings its PlaneFitStats (host/planes/plane_fit.h, the robust weights of its own
// fragment); a merge adds them, so the map's fit is exactly the fit of the union of every detection's
// weighted observations, at O(1) per merge. A voxel seen in two fragments is one voxel of the plane but
// two observations in the fit (two looks at the same surface). Planes are never dropped: a plane unseen
// for max_track_age fragments only stops being offered as a tracking query.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

#include "host/planes/plane_fit.h"
#include "host/planes/plane_set.h"
#include "host/planes/planes_from_masks.h"

namespace uniplane::host {

struct PlaneMapOptions {
  // The world voxel grid the finest voxels sit on (FragmentConfig::voxel_size_m and grid_origin_m):
  // a position x is cell round((x − grid_origin_m) / voxel_size_m).
  double voxel_size_m = 0.04;
  Eigen::Vector3d grid_origin_m = Eigen::Vector3d::Zero();
  // A plane last seen in fragment f is a tracking query of fragments f+1 .. f+max_track_age (>= 1).
  int max_track_age = 2;
  // Safety net for planes from learned queries: merge into the existing plane with the largest voxel
  // overlap when the normals are within merge_max_angle_deg (either sign), the new plane's mean surface
  // point is within merge_max_distance_m of the existing plane and the other way round (origin-free,
  // unlike comparing offsets), and the shared voxel cells are at least merge_min_overlap of the smaller
  // plane's cells. Strict by default: merging distinct nearby coplanar-looking planes is the failure mode
  // of heuristic tracking that query tracking avoids.
  bool geometric_merge = true;
  double merge_max_angle_deg = 10.0;
  double merge_max_distance_m = 0.06;
  double merge_min_overlap = 0.25;
};

using VoxelCell = std::array<int32_t, 3>;

struct MapPlane {
  int id = -1;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, n·x + d = 0, sign kept from its first fit
  double offset = 0;
  PlaneFitStats fit;  // sum over its detections
  Eigen::Vector3d center =
      Eigen::Vector3d::Zero();    // voxel-count-weighted mean of the detected centres, on the plane
  std::vector<VoxelCell> voxels;  // sorted, unique cells
  std::vector<float> embedding;   // of its best-scoring detection in its last fragment
  int first_fragment = -1, last_fragment = -1;
  std::vector<int> fragments;  // fragments that detected it, ascending
  int detections = 0;
  double score = 0;  // mean of its detections' scores

  // The sums behind center, score and embedding (maintained by PlaneMap; read-only for callers).
  struct RunningSums {
    double center_weight = 0;
    Eigen::Vector3d center_sum = Eigen::Vector3d::Zero();
    double score_sum = 0;
    double embedding_score = -1;  // score of the detection the embedding came from, in last_fragment
  } sums;
};

enum class PlaneMatch { tracked, geometric, created };

struct PlaneMapUpdate {
  std::vector<int> ids;           // per input plane, the global id it went to
  std::vector<PlaneMatch> match;  // and how
};

struct TrackQuery {
  int id = -1;
  std::vector<float> embedding;
};

enum class PlaneBoundary {
  convex_hull,    // convex_boundary of the voxels (the paper's convex planes; PlanarRecon's filled hull)
  voxel_outline,  // outline_boundary of the voxels' footprint, one voxel per cell (concave planes)
};

struct PlaneMapExportOptions {
  int64_t min_voxels = 10;  // planes with fewer voxel cells are left out (PlanarRecon exports > 10)
  PlaneBoundary boundary = PlaneBoundary::convex_hull;
  // Rigid transform from the map's frame (the engine's z-up world) to the frame the files are written in;
  // DESIGN.md §3 wants the user's own world: pass WorldAlignment::world_from_input.inverse().
  Eigen::Matrix4d output_from_map = Eigen::Matrix4d::Identity();
};

class PlaneMap {
 public:
  explicit PlaneMap(const PlaneMapOptions& options = {});

  // Fragment indices must increase strictly. Tracked planes (track_id >= 0, which must be an id of the
  // map) merge first, in input order; then each learned plane merges geometrically (when enabled) or
  // gets the next id. Throws uniplane::Error naming the fragment and plane for an unknown track id, a
  // plane without voxels or fit, or a fragment index out of order.
  PlaneMapUpdate update(int fragment_index, const std::vector<MaskPlane>& planes);

  // (id, embedding) of the planes seen within max_track_age fragments of the last update, by id.
  std::vector<TrackQuery> track_queries() const;

  const std::vector<MapPlane>& planes() const { return planes_; }  // by id (id = index)
  const MapPlane* find(int id) const;
  int last_fragment() const { return last_fragment_; }
  const PlaneMapOptions& options() const { return options_; }

  VoxelCell cell_of(const Eigen::Vector3d& position) const;
  Eigen::Vector3d position_of(const VoxelCell& cell) const;

  // One host::Plane per plane with at least min_voxels cells: id, (n, d), the convex boundary of its
  // voxels projected onto the plane (options.boundary, host/planes/plane_boundary.h) and its mesh, instance
  // colour, score, fragments, all moved by output_from_map (an Error unless it is rigid). Planes whose voxels
  // span no area are left out too; their ids go to `left_out` if given.
  PlaneSet to_plane_set(const PlaneMapExportOptions& options = {},
                        std::vector<int>* left_out = nullptr) const;

 private:
  void merge_into(MapPlane& plane, const MaskPlane& detection, const std::vector<VoxelCell>& cells,
                  int fragment);
  int geometric_match(const MaskPlane& detection, const std::vector<VoxelCell>& cells) const;

  PlaneMapOptions options_;
  std::vector<MapPlane> planes_;
  int last_fragment_ = -1;
};

}  // namespace uniplane::host
