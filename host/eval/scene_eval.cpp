#include "host/eval/scene_eval.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "engine/util/error.h"
#include "host/eval/point_sampling.h"
#include "host/export/ply_reader.h"

namespace uniplane::host {

std::string resolve_plane_mesh(const std::string& path, const std::string& role) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    const fs::path mesh = fs::path(path) / "planes_mesh.ply";
    if (!fs::is_regular_file(mesh, ec))
      throw Error(role + " " + path + ": the directory has no planes_mesh.ply");
    return mesh.string();
  }
  if (!fs::exists(path, ec)) throw Error(role + " " + path + ": no such file or directory");
  return path;
}

SceneEval evaluate_scene(const SceneInput& scene, const GeometryOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  SceneEval out;
  out.name = scene.name;
  out.pred_path = resolve_plane_mesh(scene.pred, "prediction");
  out.gt_path = resolve_plane_mesh(scene.gt, "GT");
  const PlyMesh pred = read_ply(out.pred_path);
  const PlyMesh gt = read_ply(out.gt_path);

  if (options.gt_points == GtPoints::vertices && !gt.faces.empty()) {
    // PlanarRecon compares against GT *vertices*, which presumes a dense mesh (ScanNet: ~1-2 cm).
    const double spacing = std::sqrt(mesh_area(gt.vertices, gt.faces) / double(gt.vertices.size()));
    if (spacing > options.threshold) {
      std::ostringstream s;
      s << "the GT mesh is coarse (" << spacing << " m per vertex, above the " << options.threshold
        << " m threshold): precision is understated; consider --gt-points surface";
      out.notes.push_back(s.str());
    }
  }
  out.geometry = evaluate_geometry(pred, gt, options, out.pred_path, out.gt_path);

  const std::vector<int> gt_ids = vertex_plane_ids(gt, out.gt_path);
  const std::vector<int> pred_ids = vertex_plane_ids(pred, out.pred_path);
  if (gt_ids.empty()) {
    out.notes.push_back("segmentation skipped: the GT mesh has no plane ids (colours or plane_id)");
  } else if (pred_ids.empty()) {
    out.notes.push_back("segmentation skipped: the predicted mesh has no plane ids (colours or plane_id)");
  } else {
    out.segmentation =
        segmentation_metrics(gt_ids, transfer_labels(gt.vertices, pred.vertices, pred_ids, options.threads));
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace uniplane::host
