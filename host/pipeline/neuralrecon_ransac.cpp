#include "host/pipeline/neuralrecon_ransac.h"

#include <Eigen/LU>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "engine/util/error.h"
#include "host/planes/plane_boundary.h"
#include "host/planes/plane_transform.h"
#include "host/planes/polygon_triangulation.h"

namespace uniplane::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

Eigen::Vector3d mean_camera_centre(const FragmentInputs& in) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const host::CameraView& v : in.views) c += v.pose.topRightCorner<3, 1>();
  return c / double(in.views.size());
}

}  // namespace

NeuralReconRansac neuralrecon_ransac(vk::Context& ctx, PipelineModel& model, const std::string& scene_dir,
                                     const NeuralReconRansacOptions& options) {
  host::FragmentConfig fc = options.fragments;
  fc.keep_partial_tail = true;
  return neuralrecon_ransac(ctx, model, plan_scene(scene_dir, options.read, fc), options);
}

NeuralReconRansac neuralrecon_ransac(vk::Context& ctx, PipelineModel& model, const ScenePlan& sp,
                                     const NeuralReconRansacOptions& o) {
  if (!(o.occupancy_threshold > 0 && o.occupancy_threshold < 1))
    throw Error("neuralrecon-ransac: the occupancy threshold must be in (0, 1)");
  const size_t planned = sp.plan.fragments.size();
  const size_t total = o.max_fragments > 0 ? std::min(planned, o.max_fragments) : planned;
  const double logit_threshold = std::log(o.occupancy_threshold / (1 - o.occupancy_threshold));
  NeuralReconRansac r;
  r.world_from_input = sp.scene.alignment.world_from_input;
  const int width = int(model.config().backbone.width), height = int(model.config().backbone.height);
  std::unique_ptr<host::WorldVoxels> voxels;
  const auto t_network = Clock::now();
  for (size_t f = 0; f < total; ++f) {
    const host::Fragment& fragment = sp.plan.fragments[f];
    if (fragment.frames.size() < 2) continue;  // the keep rule needs two views
    const FragmentInputs in = scene_fragment_inputs(ctx, sp.scene, fragment, width, height);
    // One grid for every fragment: their volume origins are snapped to it.
    if (!voxels)
      voxels = std::make_unique<host::WorldVoxels>(
          in.grid.voxel_size, Eigen::Vector3d(in.grid.origin[0], in.grid.origin[1], in.grid.origin[2]));
    const FragmentOutputs out = run_fragment(ctx, model, in);  // eval mode
    const int64_t n = out.coords.defined() ? out.coords.dim(0) : 0;
    size_t occupied = 0;
    if (n > 0) {
      const std::vector<int32_t> coords = out.coords.download<int32_t>();
      const std::vector<float> logits = out.occupancy.download<float>();
      const Eigen::Vector3d viewpoint = mean_camera_centre(in);
      for (int64_t i = 0; i < n; ++i) {
        if (!(logits[size_t(i)] >= logit_threshold)) continue;
        Eigen::Vector3d p;
        for (int a = 0; a < 3; ++a)
          p[a] = in.grid.origin[size_t(a)] + coords[size_t(4 * i + a)] * in.grid.voxel_size;
        voxels->add(p, viewpoint);
        ++occupied;
      }
    }
    ++r.fragments_run;
    r.fragment_grids.push_back(in.grid);
    if (o.progress) o.progress(f, total, occupied, voxels->size());
  }
  if (r.fragments_run == 0)
    throw Error(sp.scene.root + ": no fragment to run (" + std::to_string(sp.plan.keyframes.size()) +
                " keyframes; a fragment needs at least 2 views)");
  r.network_seconds = since(t_network);

  const auto t_ransac = Clock::now();
  const host::PointGraph graph = voxel_point_graph(*voxels, o.graph);
  r.cloud = graph.points;
  r.cloud_plane.assign(graph.points.size(), -1);
  host::PlaneSet aligned;
  if (graph.points.size() >= o.ransac.min_proposal_vertices) {
    const host::PlaneSegmentation seg = host::sequential_ransac(graph, o.ransac);
    for (size_t i = 0; i < seg.planes.size(); ++i) {
      const host::MeshPlane& mp = seg.planes[i];
      std::vector<Eigen::Vector3d> members;
      for (int v : mp.vertices) members.push_back(graph.points[size_t(v)]);
      std::vector<Eigen::Vector3d> loop = host::convex_boundary(mp.plane.normal, mp.plane.offset, members);
      if (loop.empty()) continue;  // its cells span no area
      host::Plane p;
      p.id = int(aligned.planes.size());
      p.normal = mp.plane.normal;
      p.offset = mp.plane.offset;
      p.color = host::instance_color(p.id);
      p.polygons = {std::move(loop)};
      host::mesh_from_polygons(p);
      for (int v : mp.vertices) r.cloud_plane[size_t(v)] = p.id;
      aligned.planes.push_back(std::move(p));
    }
  }
  r.planes = host::transform_plane_set(aligned, r.world_from_input.inverse());
  r.ransac_seconds = since(t_ransac);
  return r;
}

}  // namespace uniplane::pipeline
