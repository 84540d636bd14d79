#include "host/training/scene_samples.h"

#include <algorithm>

#include "engine/util/error.h"

namespace uniplane::host::training {

RealFragmentSample real_fragment_sample(vk::Context& ctx, const host::Scene& scene,
                                        const host::Fragment& fragment, const PlaneMeshGT& gt, int width,
                                        int height, const host::FragmentOccupancyOptions& options) {
  if (!scene.has_depth())
    throw Error("real_fragment_sample: scene '" + scene.root +
                "' has no depth: a training sample needs it for the occupancy ground truth");
  if (std::find(options.strides.begin(), options.strides.end(), 1) == options.strides.end())
    throw Error("real_fragment_sample: the occupancy strides must include 1 (the targets' finest level)");
  RealFragmentSample s;
  s.inputs = pipeline::scene_fragment_inputs(ctx, scene, fragment, width, height);
  s.inputs.occupancy = host::fragment_occupancy(ctx, scene, fragment, options);
  s.fragment = fragment.id;
  s.gt_planes_in_volume = gt_planes_in_volume(gt, fragment);
  return s;
}

int gt_planes_in_volume(const PlaneMeshGT& gt, const host::Fragment& fragment, int64_t min_plane_points) {
  const ops::FragmentGrid g = host::fragment_grid(fragment);
  std::vector<int64_t> count(gt.planes.size(), 0);
  for (size_t i = 0; i < gt.points.size(); ++i) {
    bool inside = true;
    for (int a = 0; a < 3 && inside; ++a) {
      const double u = (gt.points[i][a] - g.origin[size_t(a)]) / g.voxel_size;
      inside = u >= 0 && u < double(g.dims[size_t(a)]);
    }
    if (inside) ++count[size_t(gt.point_plane[i])];
  }
  return int(std::count_if(count.begin(), count.end(), [&](int64_t c) { return c >= min_plane_points; }));
}

std::vector<size_t> trainable_fragments(const pipeline::ScenePlan& plan, const PlaneMeshGT& gt,
                                        const TrainableFragmentOptions& options) {
  const std::string scene = "scene '" + plan.scene.root + "'";
  if (!plan.scene.has_depth())
    throw Error(scene + " has no depth: real training samples need it for the occupancy ground truth");
  if (plan.plan.fragments.empty())
    throw Error(scene + " has no fragment (" + std::to_string(plan.plan.keyframes.size()) +
                " keyframes; a fragment needs views_per_fragment of them, or keep_partial_tail)");
  if (options.min_plane_points < 1) throw Error("trainable_fragments: min_plane_points must be >= 1");
  std::vector<size_t> out;
  for (size_t f = 0; f < plan.plan.fragments.size(); ++f)
    if (gt_planes_in_volume(gt, plan.plan.fragments[f], options.min_plane_points) > 0) out.push_back(f);
  if (out.empty())
    throw Error(scene + ": no fragment volume holds a GT plane of " + gt.source + " (with at least " +
                std::to_string(options.min_plane_points) +
                " labelled vertices; is the GT in the right frame?)");
  return out;
}

TrainableScene plan_trainable_scene(const std::string& dir, const std::string& gt_dir,
                                    const host::SceneReadOptions& read, const host::FragmentConfig& fragments,
                                    const TrainableFragmentOptions& options) {
  TrainableScene s;
  s.plan = pipeline::plan_scene(dir, read, fragments);
  s.gt = load_plane_mesh_gt(gt_dir, gt_frame_to_aligned(gt_dir, s.plan.scene.alignment));
  s.fragments = trainable_fragments(s.plan, s.gt, options);
  return s;
}

}  // namespace uniplane::host::training
