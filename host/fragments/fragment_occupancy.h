// Occupancy ground truth of one fragment (issue 6, point 6): the fragment's depth frames TSDF-fused per
// level into its placed volume (engine/ops/tsdf_occupancy.h), depth beyond max_depth_m dropped as
// PlanarRecon drops depth beyond 3 m.
#pragma once

#include <vector>

#include "engine/ops/tsdf_occupancy.h"
#include "engine/ops/volume.h"
#include "engine/vk/context.h"
#include "host/fragments/fragments.h"
#include "host/io/scene.h"

namespace uniplane::host {

struct FragmentOccupancyOptions {
  std::vector<int> strides{1, 2, 4};  // 4 / 8 / 16 cm at a 4 cm fragment voxel
  double truncation_voxels = 3;
  double max_depth_m = 3.0;
  bool nest_finer_levels = true;  // see ops::OccupancyOptions (PlanarRecon: false)
  bool centre_samples = true;     // see ops::OccupancyOptions (PlanarRecon: false)
};

// The fragment's volume as the coarse-to-fine pass sees it (origin, voxel, dims).
ops::FragmentGrid fragment_grid(const Fragment& fragment);

// Throws Error naming the scene when it has no depth; image errors name the file (Scene::load_depth).
std::vector<ops::OccupancyLevel> fragment_occupancy(vk::Context& ctx, const Scene& scene,
                                                    const Fragment& fragment,
                                                    const FragmentOccupancyOptions& options = {});

}  // namespace uniplane::host
