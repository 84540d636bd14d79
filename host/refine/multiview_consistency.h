// A multi-view photometric term on the planes' geometry: each pixel of a view whose front plane is i is
// lifted onto plane i (the ray's hit with n·x + d = 0), projected into a partner view and compared with
// that view's colour there; its gradient to (n_i, d_i) follows the partner image's gradient through the
// plane-induced warp. Why beside the rasterizer's loss: the rasterizer orders hits by depth with no
// gradient, so where two uniformly coloured planes meet (the strongest geometric evidence in a room) its
// loss has no slope in n, d; warping the frames through the planes does have one wherever the frames have
// an edge, including those crossings. Images are blurred (Gaussian, `blur_px`) first to widen the capture
// range; residuals whose squared norm exceeds `truncate` (occlusions, pixels of another plane in the
// partner view) are dropped.
#pragma once

#include <cstdint>
#include <vector>

#include "host/refine/plane_params.h"
#include "host/refine/refine_views.h"

namespace uniplane::host {

struct MultiViewOptions {
  double blur_px = 1.5;
  double truncate = 0.1;  // squared RGB distance
};

class MultiViewConsistency {
 public:
  MultiViewConsistency(const RefineViews& views, const MultiViewOptions& options);

  struct Term {
    double loss = 0;  // mean over the used pixels and channels of the squared residual
    int64_t pixels = 0;
    std::vector<float> dnormals, doffsets;  // dL/dn (P, 3) at fixed d, dL/dd (P)
  };
  // Pixels of view a (an index into views.frames) with front plane ids front_id (H, W; -1: none) against
  // view b.
  Term evaluate(int a, int b, const std::vector<int32_t>& front_id, const PlaneParams& p) const;

 private:
  const RefineViews* views_;
  MultiViewOptions options_;
  std::vector<float> blurred_;  // (V, H, W, 3)
};

}  // namespace uniplane::host
