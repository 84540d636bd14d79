// Per-fragment training targets of a REAL RGB-D fragment, from a labelled plane mesh (the output of
// `uniplane gt`, or PlanarRecon's / a synth scene's planes_mesh.ply + planes.json), as PlanarRecon builds
// its voxel labels (tools/generate_planes.py save_label_full): a finest voxel x gets the plane of the
// nearest labelled GT mesh vertex when that vertex is within max_distance_m (a squared-distance test,
// 0.36 m), else −1; with require_occupied only voxels occupied in the stride-1 occupancy ground truth
// (the fragment's fused depth, host/fragments/fragment_occupancy.h) get a plane, as PlanarRecon only
// supervises GT-occupied voxels. Ties between equidistant vertices go to whichever the k-d tree finds
// first (deterministic). The rest follows FragmentTargets' contract (fragment_targets.h): planes with
// fewer than min_plane_voxels voxels dropped, the others numbered 0..Ngt−1 in increasing GT plane id
// (scene_plane = that id); normal = the GT plane's unit n as planes.json orients it (one sign per plane);
// offset o = −(n·x + d) / offset_scale_m; centre = (centroid of the plane's voxels in this fragment) − x;
// occupancy per level from the ground truth.
//
// Frames: the targets live in the frame of the fragment's poses, the engine's z-up aligned world
// (Scene::alignment.world_from_input maps the input world there). The GT files may be in another frame;
// the caller passes aligned_from_gt_frame, and gt_frame_to_aligned() derives it from the GT folder.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "host/eval/nearest_neighbors.h"
#include "host/io/scene.h"
#include "host/training/target_assembly.h"

namespace uniplane::host::training {

struct MeshTargetOptions {
  double max_distance_m = 0.36;  // nearest labelled vertex at most this far (PlanarRecon: 0.36 m)
  bool require_occupied = true;  // only voxels occupied at stride 1 get a plane
  int64_t min_plane_voxels = 4;  // >= 1: smaller planes become −1
  double offset_scale_m = 0.12;  // s (PlanarRecon's distance scale)
};

// A labelled plane mesh in the aligned frame: the planes (increasing id) and the mesh vertices that carry
// a plane id, indexed by a k-d tree. Immutable once built; copies share the tree.
struct PlaneMeshGT {
  std::string source;                       // what it was built from, for messages
  std::vector<TargetPlane> planes;          // increasing id, unit normals
  std::vector<Eigen::Vector3d> points;      // labelled vertices
  std::vector<int> point_plane;             // per point: index into planes
  std::shared_ptr<const PointIndex> index;  // over points
};

// From planes and per-vertex plane ids (−1 = no plane; those vertices are left out). Throws Error naming
// `source` for a duplicate plane id, a non-finite or non-unit normal (|1 − |n|| > 1e-4), a non-finite
// offset or vertex, a vertex id list of the wrong size, a vertex id no plane has, or no labelled vertex.
PlaneMeshGT make_plane_mesh_gt(std::vector<TargetPlane> planes, const std::vector<Eigen::Vector3d>& vertices,
                               const std::vector<int>& vertex_plane, const std::string& source);

// GT_DIR/planes_mesh.ply (plane ids as a plane_id/label property or PlanarRecon's id colours; read_ply)
// and GT_DIR/planes.json (the planes' n, d; read_planes_json), moved into the aligned frame by
// aligned_from_gt_frame (x_aligned = T · x_gt; n' = R n, d' = d − n'·t). Throws Error naming the file and
// the rule: a missing file, a PLY without plane ids, a vertex id planes.json does not list, no labelled
// vertex, non-finite coordinates, or a transform that is not rigid (rotation + translation, last row
// 0 0 0 1, to 1e-6).
PlaneMeshGT load_plane_mesh_gt(const std::string& gt_dir, const Eigen::Matrix4d& aligned_from_gt_frame);

// aligned_from_gt_frame for a GT folder and the scene as this engine read it (its WorldAlignment):
//  - no GT_DIR/run.json (a synth scene folder, PlanarRecon's GT): the files are in the scene's input
//    world: scene.world_from_input;
//  - run.json with a "frame" string starting with "input" (as `uniplane detect` writes it): the input
//    world too: scene.world_from_input;
//  - otherwise run.json must hold the alignment its writer applied (scene.world_from_input, as `uniplane gt`
//    writes it, or a top-level world_from_input) and the files are in that writer's aligned world:
//    scene.world_from_input · (gt's world_from_input)⁻¹ (the identity when both read the scene alike).
// Throws Error naming run.json when it cannot be parsed, names another frame, or lacks the matrix.
Eigen::Matrix4d gt_frame_to_aligned(const std::string& gt_dir, const WorldAlignment& scene_alignment);

// The targets on host arrays (levels, finest and occupancy as fragment_targets takes them). Throws Error
// for a bad option, a finest level of stride != 1, a level stride without ground truth, or
// require_occupied without stride-1 ground truth.
FragmentTargets mesh_fragment_targets(const PlaneMeshGT& gt, const ops::FragmentGrid& grid,
                                      const LevelVoxels& finest, const std::vector<LevelVoxels>& levels,
                                      const std::vector<ops::OccupancyLevel>& occupancy,
                                      const MeshTargetOptions& options = {});

// The same for a pipeline run (downloads every level's voxels; in.occupancy must hold every level's
// stride).
FragmentTargets mesh_fragment_targets(const PlaneMeshGT& gt, const pipeline::FragmentInputs& in,
                                      const pipeline::FragmentOutputs& out,
                                      const MeshTargetOptions& options = {});

}  // namespace uniplane::host::training
