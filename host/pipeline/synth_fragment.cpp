#include "host/pipeline/synth_fragment.h"

#include <Eigen/Core>

#include <string>

#include "engine/util/error.h"
#include "host/fragments/fragment_config.h"
#include "host/fragments/fragment_volume.h"
#include "host/synth/camera_path.h"
#include "host/synth/scene_generator.h"

namespace uniplane::pipeline {

std::vector<ops::OccupancyLevel> fuse_rendered_truth(vk::Context& ctx,
                                                     const std::vector<host::CameraView>& views,
                                                     std::vector<std::vector<float>> depths,
                                                     const ops::FragmentGrid& grid,
                                                     const std::vector<int>& strides, double max_depth_m) {
  if (depths.size() != views.size())
    throw Error("fuse_rendered_truth: " + std::to_string(depths.size()) + " depth maps for " +
                std::to_string(views.size()) + " views");
  std::vector<ops::DepthFrame> frames;
  for (size_t v = 0; v < views.size(); ++v) {
    const host::CameraView& view = views[v];
    ops::DepthFrame d;
    d.width = view.width;
    d.height = view.height;
    d.depth = std::move(depths[v]);
    if (d.depth.size() != size_t(d.width) * size_t(d.height))
      throw Error("fuse_rendered_truth: view " + std::to_string(v) +
                  ": depth map size disagrees with the view");
    for (float& z : d.depth)
      if (z > max_depth_m) z = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) d.view.K[size_t(3 * i + j)] = view.K(i, j);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) d.view.camera_to_world[size_t(4 * i + j)] = view.pose(i, j);
    frames.push_back(std::move(d));
  }
  ops::OccupancyOptions oo;
  oo.origin = grid.origin;
  oo.finest_voxel_size = grid.voxel_size;
  for (int a = 0; a < 3; ++a) oo.finest_dims[size_t(a)] = grid.dims[size_t(a)];
  oo.strides = strides;
  return ops::fuse_occupancy_levels(ctx, frames, oo);
}

// PlanarRecon drops depth beyond 3 m before fusing the ground truth.
constexpr double kMaxTruthDepthM = 3.0;

SynthFragment synth_fragment(vk::Context& ctx, const SynthFragmentOptions& o) {
  if (o.views < 1 || o.frame_step < 1 || o.start_frame < 0 || o.width < 16 || o.height < 16)
    throw Error(
        "synth_fragment: views and frame_step must be >= 1, start_frame >= 0 and the images at least 16x16");
  const int last_frame = o.start_frame + (o.views - 1) * o.frame_step;
  const int path_frames = o.path_frames > 0 ? o.path_frames : o.start_frame + o.views * o.frame_step;
  if (path_frames <= last_frame)
    throw Error("synth_fragment: path_frames " + std::to_string(o.path_frames) +
                " ends before the last view (frame " + std::to_string(last_frame) + ")");
  const host::synth::SynthScene scene = host::synth::generate_scene(o.scene_seed);
  const auto path = host::synth::camera_path(scene, path_frames, o.scene_seed);
  host::synth::SynthRenderer renderer(ctx, scene);
  SynthFragment f;
  const Eigen::Matrix3d K = host::synth::scannet_like_K(o.width, o.height);
  std::vector<float> pixels;
  for (int v = 0; v < o.views; ++v) {
    const Eigen::Matrix4d& pose = path[size_t(o.start_frame + v * o.frame_step)];
    f.inputs.views.push_back({pose, K, o.width, o.height});
    f.frames.push_back(renderer.render(pose, K, o.width, o.height, {}));
    const host::synth::RenderedFrame& r = f.frames.back();
    const cv::Mat rgb(r.height, r.width, CV_8UC3, const_cast<uint8_t*>(r.rgb.data()));
    append_normalised(rgb, o.width, o.height, pixels);
  }
  f.inputs.images = Tensor::from(ctx, {int64_t(o.views), o.height, o.width, 3}, pixels, "fragment_images");
  host::FragmentConfig fc;
  fc.volume_voxels = o.volume_voxels;
  fc.voxel_size_m = o.voxel_size_m;
  const host::VolumePlacement place =
      host::place_fragment_volume(host::frustum_union(f.inputs.views, fc.frustum_depth_m), fc);
  for (int a = 0; a < 3; ++a) {
    f.inputs.grid.origin[size_t(a)] = place.origin_m[a];
    f.inputs.grid.dims[size_t(a)] = fc.volume_voxels[size_t(a)];
  }
  f.inputs.grid.voxel_size = fc.voxel_size_m;
  if (!o.occupancy_strides.empty()) {
    std::vector<std::vector<float>> depths;
    for (const auto& r : f.frames) depths.push_back(r.depth);
    f.inputs.occupancy = fuse_rendered_truth(ctx, f.inputs.views, std::move(depths), f.inputs.grid,
                                             o.occupancy_strides, kMaxTruthDepthM);
  }
  return f;
}

std::vector<SynthFragmentOptions> consecutive_fragments(const SynthFragmentOptions& first, int count) {
  if (count < 1) throw Error("consecutive_fragments: count must be >= 1 (got " + std::to_string(count) + ")");
  const int span = first.views * first.frame_step;
  std::vector<SynthFragmentOptions> out(size_t(count), first);
  for (int k = 0; k < count; ++k) {
    out[size_t(k)].start_frame = first.start_frame + k * span;
    out[size_t(k)].path_frames = first.start_frame + count * span;
  }
  return out;
}

}  // namespace uniplane::pipeline
