#include "host/fragments/fragment_occupancy.h"

#include "engine/util/error.h"

namespace uniplane::host {

ops::FragmentGrid fragment_grid(const Fragment& fragment) {
  ops::FragmentGrid g;
  for (int a = 0; a < 3; ++a) {
    g.origin[size_t(a)] = fragment.volume.origin_m[a];
    g.dims[size_t(a)] = fragment.volume_voxels[size_t(a)];
  }
  g.voxel_size = fragment.voxel_size_m;
  return g;
}

std::vector<ops::OccupancyLevel> fragment_occupancy(vk::Context& ctx, const Scene& scene,
                                                    const Fragment& fragment,
                                                    const FragmentOccupancyOptions& options) {
  if (!scene.has_depth())
    throw Error("fragment occupancy: scene '" + scene.root + "' has no depth frames to fuse");
  std::vector<ops::DepthFrame> frames;
  for (size_t i : fragment.frames) {
    const cv::Mat depth = scene.load_depth(i, options.max_depth_m);
    const Frame& f = scene.frames[i];
    ops::DepthFrame d;
    d.width = depth.cols;
    d.height = depth.rows;
    d.depth.resize(size_t(depth.total()));
    for (int y = 0; y < depth.rows; ++y)
      for (int x = 0; x < depth.cols; ++x)
        d.depth[size_t(y) * size_t(depth.cols) + size_t(x)] = depth.at<float>(y, x);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) d.view.K[size_t(r * 3 + c)] = f.K_depth(r, c);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) d.view.camera_to_world[size_t(r * 4 + c)] = f.pose(r, c);
    frames.push_back(std::move(d));
  }
  const ops::FragmentGrid grid = fragment_grid(fragment);
  ops::OccupancyOptions o;
  o.origin = grid.origin;
  o.finest_voxel_size = grid.voxel_size;
  for (int a = 0; a < 3; ++a) o.finest_dims[size_t(a)] = grid.dims[size_t(a)];
  o.strides = options.strides;
  o.truncation_voxels = options.truncation_voxels;
  o.nest_finer_levels = options.nest_finer_levels;
  o.centre_samples = options.centre_samples;
  return ops::fuse_occupancy_levels(ctx, frames, o);
}

}  // namespace uniplane::host
