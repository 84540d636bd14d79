#include "host/pipeline/synth_fragment.h"

#include <Eigen/Core>

#include "engine/vk/error.h"
#include "host/fragments/fragment_config.h"
#include "host/fragments/fragment_volume.h"
#include "host/synth/camera_path.h"
#include "host/synth/scene_generator.h"

namespace uniplane::pipeline {

namespace {

// PlanarRecon drops depth beyond 3 m before fusing the ground truth.
constexpr float kMaxTruthDepthM = 3.0f;

std::vector<ops::OccupancyLevel> fuse_truth(vk::Context& ctx, const SynthFragment& f,
                                            const std::vector<int>& strides) {
  std::vector<ops::DepthFrame> frames;
  for (size_t v = 0; v < f.frames.size(); ++v) {
    const host::CameraView& view = f.inputs.views[v];
    ops::DepthFrame d;
    d.width = f.frames[v].width;
    d.height = f.frames[v].height;
    d.depth = f.frames[v].depth;
    for (float& z : d.depth)
      if (z > kMaxTruthDepthM) z = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) d.view.K[size_t(3 * i + j)] = view.K(i, j);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) d.view.camera_to_world[size_t(4 * i + j)] = view.pose(i, j);
    frames.push_back(std::move(d));
  }
  const ops::FragmentGrid& g = f.inputs.grid;
  ops::OccupancyOptions oo;
  oo.origin = g.origin;
  oo.finest_voxel_size = g.voxel_size;
  for (int a = 0; a < 3; ++a) oo.finest_dims[size_t(a)] = g.dims[size_t(a)];
  oo.strides = strides;
  return ops::fuse_occupancy_levels(ctx, frames, oo);
}

}  // namespace

SynthFragment synth_fragment(vk::Context& ctx, const SynthFragmentOptions& o) {
  if (o.views < 1 || o.frame_step < 1 || o.width < 16 || o.height < 16)
    throw Error("synth_fragment: views and frame_step must be >= 1 and the images at least 16x16");
  const host::synth::SynthScene scene = host::synth::generate_scene(o.scene_seed);
  const auto path = host::synth::camera_path(scene, o.views * o.frame_step, o.scene_seed);
  host::synth::SynthRenderer renderer(ctx, scene);
  SynthFragment f;
  const Eigen::Matrix3d K = host::synth::scannet_like_K(o.width, o.height);
  std::vector<float> pixels;
  for (int v = 0; v < o.views; ++v) {
    const Eigen::Matrix4d& pose = path[size_t(v * o.frame_step)];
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
  if (!o.occupancy_strides.empty()) f.inputs.occupancy = fuse_truth(ctx, f, o.occupancy_strides);
  return f;
}

}  // namespace uniplane::pipeline
