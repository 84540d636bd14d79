#include "host/eval/geometry_metrics.h"

#include <algorithm>
#include <cmath>

#include "engine/util/error.h"
#include "host/eval/nearest_neighbors.h"
#include "host/eval/point_sampling.h"

namespace uniplane::host {

GeometryMetrics point_set_metrics(const std::vector<Eigen::Vector3d>& pred,
                                  const std::vector<Eigen::Vector3d>& gt, double threshold,
                                  unsigned threads) {
  if (pred.empty() || gt.empty()) throw Error("point_set_metrics: a point set is empty");
  const PointIndex gt_index(gt), pred_index(pred);
  const std::vector<double> d_pred = gt_index.nearest_distances(pred, threads);  // pred -> GT
  const std::vector<double> d_gt = pred_index.nearest_distances(gt, threads);    // GT -> pred
  auto mean = [](const std::vector<double>& d) {
    double s = 0.0;
    for (double x : d) s += x;
    return s / double(d.size());
  };
  auto below = [threshold](const std::vector<double>& d) {
    size_t n = 0;
    for (double x : d) n += x < threshold;
    return double(n) / double(d.size());
  };
  GeometryMetrics m;
  m.acc = mean(d_pred);
  m.comp = mean(d_gt);
  m.prec = below(d_pred);
  m.recall = below(d_gt);
  m.fscore = m.prec + m.recall > 0.0 ? 2.0 * m.prec * m.recall / (m.prec + m.recall) : 0.0;
  m.chamfer = 0.5 * (m.acc + m.comp);
  m.pred_points = pred.size();
  m.gt_points = gt.size();
  return m;
}

size_t surface_sample_count(const PlyMesh& mesh, const GeometryOptions& options) {
  const double by_area = std::ceil(mesh_area(mesh.vertices, mesh.faces) * options.samples_per_m2);
  const double n = std::max(2.0 * double(mesh.vertices.size()), by_area);
  return size_t(std::min(n, double(options.max_samples)));
}

GeometryMetrics evaluate_geometry(const PlyMesh& pred, const PlyMesh& gt, const GeometryOptions& options,
                                  const std::string& pred_name, const std::string& gt_name) {
  if (pred.vertices.empty() || pred.faces.empty())
    throw Error(pred_name + ": the predicted mesh is empty (" + std::to_string(pred.vertices.size()) +
                " vertices, " + std::to_string(pred.faces.size()) + " faces); its surface cannot be sampled");
  if (gt.vertices.empty()) throw Error(gt_name + ": the GT mesh has no vertices");
  auto sample = [&](const PlyMesh& mesh, const std::string& name, uint64_t seed) {
    if (!(mesh_area(mesh.vertices, mesh.faces) > 0.0))
      throw Error(name + ": the mesh has no surface area to sample (degenerate triangles)");
    return sample_surface(mesh.vertices, mesh.faces, surface_sample_count(mesh, options), seed);
  };
  const std::vector<Eigen::Vector3d> pred_samples = sample(pred, pred_name, options.seed);
  std::vector<Eigen::Vector3d> gt_raw;
  if (options.gt_points == GtPoints::surface) {
    if (gt.faces.empty()) throw Error(gt_name + ": the GT mesh has no faces to sample (use GT vertices)");
    gt_raw = sample(gt, gt_name, options.seed + 1);
  } else {
    gt_raw = gt.vertices;
  }
  GeometryMetrics m =
      point_set_metrics(voxel_downsample(pred_samples, options.voxel_size),
                        voxel_downsample(gt_raw, options.voxel_size), options.threshold, options.threads);
  m.pred_samples = pred_samples.size();
  return m;
}

}  // namespace uniplane::host
