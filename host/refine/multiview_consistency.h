// A multi-view photometric term on the planes' geometry: each pixel of a view whose front plane is i is
// lifted onto plane i (the ray's hit with n·x + d = 0), projected into a partner view and compared with
// that view's colour there; its gradient to (n_i, d_i) follows the partner image's gradient through the
// plane-induced warp. Why beside the rasterizer's loss: the rasterizer orders hits by depth with no
// gradient, so where two uniformly coloured planes meet (the strongest geometric evidence in a room) its
// loss has no slope in n, d; warping the frames through the planes does have one wherever the frames have
// an edge, including those crossings. Images are blurred (Gaussian, `blur_px`) first to widen the capture
// range; pixels within twice the blur of a plane's edge (in either view's front ids) are left out, as the
// blur mixes the neighbour's colours in there and the rasterized boundary is least exact; residuals are
// weighed by Cauchy's robust loss (scale² `robust_scale`), so occlusions and clutter
// count little.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "host/refine/plane_params.h"
#include "host/refine/refine_views.h"

namespace uniplane::host {

struct MultiViewOptions {
  double blur_px = 1.5;
  double robust_scale = 1e-3;  // σ² of Cauchy's ρ (squared RGB distance)
  // Match the partner's colours to the view's by a per-channel gain (the pair's least-squares fit)
  // before comparing: frames differ in exposure and white balance. The gain is held fixed in the
  // gradient (exact for the squared loss, whose minimiser it is).
  bool compensate_exposure = true;
  // Pixels within this many pixels of a plane edge (in either view's front ids) are left out.
  int edge_margin_px = 3;
};

class MultiViewConsistency {
 public:
  MultiViewConsistency(const RefineViews& views, const MultiViewOptions& options);

  struct Term {
    double loss = 0;  // mean over the used pixels and channels of the squared residual
    int64_t pixels = 0;
    std::vector<float> dnormals, doffsets;  // dL/dn (P, 3) at fixed d, dL/dd (P)
    std::array<double, 3> gain{1, 1, 1};    // the partner's colour gain used (1 without compensation)
    // With a frame: per plane the Gauss-Newton system of the robust loss (IRLS weights) in coordinates
    // (α, β, γ) where the plane is n·(x - c) + h = 0 about its pivot c, ∂n/∂α, ∂n/∂β are given and
    // ∂h/∂γ = 1. JᵀWJ (P, 3, 3) and JᵀWr (P, 3), not normalised by the pixel count.
    std::vector<double> jtj, jtr;
    std::vector<double> plane_loss;     // (P) with a frame: the sum of ρ over each plane's pixels
    std::vector<int64_t> plane_pixels;  // (P) with a frame: their count
  };
  // Pixels of view a (an index into views.frames) with front plane ids front_id (H, W; -1: none) against
  // view b.
  // With partner_id (view b's front ids), pixels whose partner pixel shows another plane are dropped.
  // With frame (P, 9: pivot c, ∂n/∂α, ∂n/∂β), also the Gauss-Newton system (Term::jtj, jtr).
  Term evaluate(int a, int b, const std::vector<int32_t>& front_id, const PlaneParams& p,
                const std::vector<int32_t>* partner_id = nullptr,
                const std::vector<double>* frame = nullptr) const;

  // A view's front ids with its pixels off the planes' edges marked, for evaluating it many times (each
  // evaluate above marks both views again).
  struct ViewIds {
    std::vector<int32_t> id;
    std::vector<uint8_t> interior;  // 1: no other id within edge_margin_px
  };
  ViewIds view_ids(std::vector<int32_t> front_id) const;
  Term evaluate(int a, int b, const ViewIds& ia, const PlaneParams& p, const ViewIds* ib,
                const std::vector<double>* frame = nullptr) const;

  const MultiViewOptions& options() const { return options_; }

 private:
  struct Sample;
  const RefineViews* views_;
  MultiViewOptions options_;
  std::vector<float> blurred_;  // (V, H, W, 3)
};

}  // namespace uniplane::host
