// TSDF fusion of an RGB-D scene's depth frames on the GPU (engine/ops/tsdf): the volume's bounds come
// from the back-projected depth, then every frame is integrated, a few frames per submission, with its
// colour image (resampled onto the depth pixels) averaged into a colour volume with the same weights.
#pragma once

#include <functional>

#include "engine/ops/tsdf.h"
#include "engine/vk/context.h"
#include "host/io/scene.h"

namespace uniplane::host {

struct DepthFusionOptions {
  double voxel_size = 0.02;  // m
  double truncation = 0.08;  // m
  // Behind the surface the update stops at behind_voxels voxels (at most the truncation) and weighs
  // 1 + sdf / truncation: grazing views of convex edges then no longer round them off (on the box room
  // test scene the worst mesh vertex is 6 mm off instead of 34 mm; tests/marching_cubes_test.cpp).
  double behind_voxels = 2.0;
  bool behind_dropoff = true;
  bool color = true;       // also fuse the colour images (mesh vertex colours, plane colours)
  double max_depth = 5.0;  // m: farther depth is dropped (Kinect noise grows with depth²)
  int frame_step = 1;      // fuse every n-th frame
  // Bounds: the [q, 1 - q] quantiles of the back-projected points per axis (drops flying pixels),
  // grown by the truncation plus two voxels.
  double bounds_quantile = 0.001;
  int64_t max_voxels = 400'000'000;  // refuse larger volumes (name a larger voxel instead)
  int frames_per_submit = 8;
};

// done, total frames; called after each submission.
using FusionProgress = std::function<void(size_t, size_t)>;

// The volume options fusion uses: truncation, the behind-surface rules, colour.
ops::TsdfOptions tsdf_options(const DepthFusionOptions& options);

// The frame indices fusion uses (every frame_step-th).
std::vector<int> fused_frames(const Scene& scene, const DepthFusionOptions& options);

// Frame i's colour image resampled onto its depth pixels (nearest colour pixel of each depth pixel's
// ray: colour and depth share the camera centre, K and K_depth may differ), packed 0x00BBGGRR.
std::vector<uint32_t> color_on_depth_pixels(const Scene& scene, size_t i);

// Throws Error naming the scene for a scene without depth, no valid depth at all, bad options or a
// volume over max_voxels; image errors name the file (Scene::load_depth, Scene::load_color).
ops::TsdfHostVolume fuse_depth(vk::Context& ctx, const Scene& scene, const DepthFusionOptions& options,
                               const FusionProgress& progress = {});

}  // namespace uniplane::host
