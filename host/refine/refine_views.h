// The frames refinement renders and compares against: colour images resized to a working width (area
// averaging), intrinsics scaled with them (pixel centres on integer coordinates), poses as the scene has
// them (the reader's z-up world), split into training and held-out validation frames.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/ops/plane_raster.h"
#include "host/io/scene.h"

namespace uniplane::host {

struct RefineViews {
  int64_t width = 0, height = 0;
  std::vector<int> frames;        // scene frame indices
  std::vector<float> intrinsics;  // (V, 4)
  std::vector<float> poses;       // (V, 4, 4)
  std::vector<float> images;      // (V, H, W, 3) in [0, 1]
  int64_t views() const { return int64_t(frames.size()); }
  // The cameras and images of views `which` (indices into frames), on the device.
  ops::RasterCameras cameras(vk::Context& ctx, const std::vector<int>& which) const;
  std::vector<float> images_of(const std::vector<int>& which) const;
};

// `count` frames evenly spaced over the scene (all when it has fewer), resized to `width` pixels wide.
// Throws Error naming the scene when it has no frame or width is not positive.
RefineViews load_refine_views(const Scene& scene, int count, int width);

}  // namespace uniplane::host
