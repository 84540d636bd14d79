#include "host/training/mesh_targets.h"

#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "engine/util/error.h"
#include "engine/util/input_limits.h"
#include "host/export/planes_json.h"
#include "host/export/ply_reader.h"
#include "host/pipeline/pipeline.h"
#include "host/volume_net/coarse_to_fine.h"

namespace uniplane::host::training {

namespace {

namespace fs = std::filesystem;

constexpr const char* kOp = "mesh_fragment_targets";

bool finite(const Eigen::Vector3d& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

// Rotation + translation with last row 0 0 0 1, to 1e-6.
bool rigid(const Eigen::Matrix4d& T) {
  if (!T.allFinite()) return false;
  if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6) return false;
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-6 &&
         R.determinant() > 0;
}

Eigen::Matrix4d read_matrix(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 4) throw Error(where + ": expected a 4x4 matrix (4 rows of 4 numbers)");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    if (!j[size_t(r)].is_array() || j[size_t(r)].size() != 4)
      throw Error(where + ": expected a 4x4 matrix (4 rows of 4 numbers)");
    for (int c = 0; c < 4; ++c) {
      if (!j[size_t(r)][size_t(c)].is_number()) throw Error(where + ": matrix entries must be numbers");
      m(r, c) = j[size_t(r)][size_t(c)].get<double>();
    }
  }
  return m;
}

}  // namespace

PlaneMeshGT make_plane_mesh_gt(std::vector<TargetPlane> planes, const std::vector<Eigen::Vector3d>& vertices,
                               const std::vector<int>& vertex_plane, const std::string& source) {
  std::sort(planes.begin(), planes.end(),
            [](const TargetPlane& a, const TargetPlane& b) { return a.id < b.id; });
  std::map<int, int> index_of;
  for (size_t k = 0; k < planes.size(); ++k) {
    TargetPlane& p = planes[k];
    const std::string which = source + ": plane " + std::to_string(p.id);
    if (p.id < 0) throw Error(which + ": plane ids must be >= 0");
    if (!index_of.emplace(p.id, int(k)).second) throw Error(which + ": duplicate plane id");
    if (!finite(p.normal) || std::abs(p.normal.norm() - 1) > 1e-4)
      throw Error(which + ": the normal must be finite and of unit length");
    if (!std::isfinite(p.offset)) throw Error(which + ": the offset must be finite");
    p.normal.normalize();
  }
  if (vertex_plane.size() != vertices.size())
    throw Error(source + ": " + std::to_string(vertex_plane.size()) + " vertex plane ids for " +
                std::to_string(vertices.size()) + " vertices");
  PlaneMeshGT gt;
  gt.source = source;
  for (size_t v = 0; v < vertices.size(); ++v) {
    if (!finite(vertices[v])) throw Error(source + ": vertex " + std::to_string(v) + " is not finite");
    if (vertex_plane[v] < 0) continue;
    const auto it = index_of.find(vertex_plane[v]);
    if (it == index_of.end())
      throw Error(source + ": vertex " + std::to_string(v) + " has plane id " +
                  std::to_string(vertex_plane[v]) + ", which no plane has");
    gt.points.push_back(vertices[v]);
    gt.point_plane.push_back(it->second);
  }
  if (gt.points.empty()) throw Error(source + ": no vertex carries a plane id (no labelled vertex)");
  gt.planes = std::move(planes);
  gt.index = std::make_shared<const PointIndex>(gt.points);
  return gt;
}

PlaneMeshGT load_plane_mesh_gt(const std::string& gt_dir, const Eigen::Matrix4d& aligned_from_gt_frame) {
  const std::string mesh_path = (fs::path(gt_dir) / "planes_mesh.ply").string();
  const std::string planes_path = (fs::path(gt_dir) / "planes.json").string();
  for (const std::string& p : {mesh_path, planes_path})
    if (!fs::is_regular_file(p))
      throw Error(p +
                  ": missing (a plane GT folder holds planes_mesh.ply and planes.json, as `uniplane gt` "
                  "writes them)");
  if (!rigid(aligned_from_gt_frame))
    throw Error(gt_dir + ": aligned_from_gt_frame must be a rigid transform (rotation + translation)");
  const Eigen::Matrix3d R = aligned_from_gt_frame.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = aligned_from_gt_frame.topRightCorner<3, 1>();

  const PlyMesh mesh = read_ply(mesh_path);
  const std::vector<int> ids = vertex_plane_ids(mesh, mesh_path);
  if (ids.empty())
    throw Error(mesh_path +
                ": the PLY has no plane ids (a plane_id or label vertex property, or PlanarRecon's "
                "id colours)");
  const PlaneSet set = read_planes_json(planes_path);
  std::vector<TargetPlane> planes;
  for (const Plane& p : set.planes) {
    const Eigen::Vector3d n = R * p.normal;
    planes.push_back({p.id, n, p.offset - n.dot(t)});
  }
  std::vector<Eigen::Vector3d> vertices(mesh.vertices.size());
  for (size_t v = 0; v < vertices.size(); ++v) vertices[v] = R * mesh.vertices[v] + t;
  return make_plane_mesh_gt(std::move(planes), vertices, ids,
                            mesh_path + " (planes from " + planes_path + ")");
}

Eigen::Matrix4d gt_frame_to_aligned(const std::string& gt_dir, const WorldAlignment& scene_alignment) {
  const std::string run_path = (fs::path(gt_dir) / "run.json").string();
  if (!fs::exists(run_path)) return scene_alignment.world_from_input;
  limits::check_file_size(run_path, limits::kMaxJsonFileBytes, "the size of run.json");
  std::ifstream in(run_path);
  if (!in) throw Error(run_path + ": cannot open the file");
  nlohmann::json run;
  try {
    run = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(run_path + ": not valid JSON: " + e.what());
  }
  if (!run.is_object()) throw Error(run_path + ": expected a JSON object");
  if (run.contains("frame")) {
    if (!run["frame"].is_string()) throw Error(run_path + ": \"frame\" must be a string");
    const std::string frame = run["frame"].get<std::string>();
    if (frame.rfind("input", 0) == 0) return scene_alignment.world_from_input;
    if (frame.rfind("aligned", 0) != 0)
      throw Error(run_path + ": unknown frame \"" + frame +
                  "\" (expected one starting with input or aligned)");
  }
  const nlohmann::json* m = nullptr;
  if (run.contains("scene") && run["scene"].is_object() && run["scene"].contains("world_from_input"))
    m = &run["scene"]["world_from_input"];
  else if (run.contains("world_from_input"))
    m = &run["world_from_input"];
  if (!m)
    throw Error(run_path +
                ": no world_from_input (scene.world_from_input or top level): the GT's frame is unknown");
  const Eigen::Matrix4d gt_from_input = read_matrix(*m, run_path + ": world_from_input");
  if (!rigid(gt_from_input)) throw Error(run_path + ": world_from_input is not a rigid transform");
  return scene_alignment.world_from_input * gt_from_input.inverse();
}

FragmentTargets mesh_fragment_targets(const PlaneMeshGT& gt, const ops::FragmentGrid& grid,
                                      const LevelVoxels& finest, const std::vector<LevelVoxels>& levels,
                                      const std::vector<ops::OccupancyLevel>& occupancy,
                                      const MeshTargetOptions& o) {
  if (!(o.max_distance_m > 0) || o.min_plane_voxels < 1 || !(o.offset_scale_m > 0))
    throw Error(std::string(kOp) +
                ": options need max_distance_m > 0, min_plane_voxels >= 1 and offset_scale_m > 0");
  if (!gt.index || gt.points.size() != gt.point_plane.size())
    throw Error(std::string(kOp) +
                ": the GT plane mesh is not built (make_plane_mesh_gt / load_plane_mesh_gt)");
  if (finest.stride != 1)
    throw Error(std::string(kOp) + ": the finest level must have stride 1, got " +
                std::to_string(finest.stride));
  if (o.require_occupied && !has_occupancy_stride(occupancy, 1))
    throw Error(std::string(kOp) + ": require_occupied needs occupancy ground truth at stride 1");

  FragmentTargets t;
  t.occupancy = occupancy_targets(grid, levels, occupancy, kOp);

  const volume_net::OracleOccupancy oracle(grid, occupancy);
  const double max_d2 = o.max_distance_m * o.max_distance_m;
  std::vector<int> source(finest.coords.size(), -1);
  std::vector<size_t> nearest;
  std::vector<double> d2;
  for (size_t v = 0; v < source.size(); ++v) {
    const auto& c = finest.coords[v];
    if (o.require_occupied && !oracle.occupied(1, c[0], c[1], c[2])) continue;
    gt.index->knn(voxel_position(grid, c), 1, nearest, d2);
    if (!nearest.empty() && d2[0] <= max_d2) source[v] = gt.point_plane[nearest[0]];
  }
  assign_plane_targets(t, grid, finest, source, gt.planes, o.min_plane_voxels, o.offset_scale_m);
  return t;
}

FragmentTargets mesh_fragment_targets(const PlaneMeshGT& gt, const pipeline::FragmentInputs& in,
                                      const pipeline::FragmentOutputs& out,
                                      const MeshTargetOptions& options) {
  if (out.levels.empty()) throw Error(std::string(kOp) + ": the fragment outputs have no levels");
  const std::vector<LevelVoxels> levels = output_level_voxels(out);
  return mesh_fragment_targets(gt, in.grid, levels.back(), levels, in.occupancy, options);
}

}  // namespace uniplane::host::training
