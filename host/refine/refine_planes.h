// Plane refinement by differentiable rasterization (UniPlane §3.4): the planes' geometry (n, d, centre),
// boundary radii and polar colour textures fitted by Adam to the photometric MSE between their render
// (ops::plane_raster, front-to-back compositing) and the frames. Frames: evenly spaced over the video,
// every holdout_every-th held out; training steps take batch_views training frames in turn; every
// eval_every steps the held-out PSNR is measured and the best parameters kept; training stops after
// `patience` evaluations without improvement (or max_steps). The texture starts from the frames: each
// texel the mean of the training pixels whose front hit falls nearest to it (the plane colour where none).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "host/io/scene.h"
#include "host/planes/plane_set.h"
#include "host/refine/multiview_align.h"
#include "host/refine/multiview_consistency.h"
#include "host/refine/plane_mlp.h"
#include "host/refine/plane_params.h"
#include "host/refine/refine_views.h"

namespace uniplane::host {

struct RefineOptions {
  PlaneModelShape model;
  int frames = 24;        // frames used (evenly spaced)
  int holdout_every = 4;  // every n-th of them held out for validation
  int width = 128;        // working image width (pixels)
  int batch_views = 3;
  int max_steps = 300;
  int eval_every = 20;
  int patience = 3;
  double lr_normal = 5e-4, lr_offset = 5e-4, lr_centre = 5e-3, lr_radii = 3e-3, lr_texture = 2e-2;
  double area_prior = 0;           // inward pull on the radii, relative to their mean photometric gradient
  double final_lr_fraction = 0.1;  // cosine decay of the step sizes to this fraction at max_steps
  double beta1 = 0.9, beta2 = 0.999;
  float tau = 0.02f;  // boundary softness (m)
  // The rasterizer's soft depth order γ (m; engine/ops/plane_raster.h), in training and in the held-out
  // PSNR: where two planes cross, the crossing's place in the frames then pulls on both planes' n and d;
  // 0: the hard order.
  float depth_softness = 0.0f;
  bool refine_geometry = true;  // n, d, centres
  // Whether the photometric fit also moves n, d and the centres after a multi-view alignment (without
  // one it always does). Off by default: its loss is fitted as well by wrong planes whose boundary and
  // texture compensate (it undoes the alignment's geometry), so then the geometry comes from the
  // alignment and the fit shapes boundary and colour.
  bool photometric_geometry = false;
  bool refine_boundary = true;  // radii (the raw samples; with mlp every MLP weight is refined)
  bool init_texture_from_frames = true;
  // Weight of the multi-view term (host/refine/multiview_consistency.h) on n, d: each training view's
  // pixels warped through their front plane into the training view multiview_stride places later (or
  // earlier, on odd steps); 0: off. A wider stride is a wider baseline: more parallax per metre of depth.
  double multiview = 0;
  // The partner views and the Gauss-Newton alignment of the geometry by the same term
  // (host/refine/multiview_align.h), run before the photometric fit when its iterations > 0.
  MultiViewAlignOptions multiview_align;
  MultiViewOptions multiview_options;
  // The boundary and colour as the MLPs f_b, f_c (host/refine/plane_mlp.h), fitted to the initial radii
  // and texture and then refined through them (AdamW on the device, step lr_mlp), instead of the raw
  // samples; the area prior does not apply to them.
  bool mlp = false;
  PlaneMlpShape mlp_shape;
  PlaneMlpFitOptions mlp_fit;
  double lr_mlp = 1e-3;
};

// Throws Error naming `what` and the rule broken when an option is out of range (so that a caller can
// refuse them before any work).
void validate_refine_options(const RefineOptions& o, const std::string& what);

struct RefineResult {
  PlaneParams initial, refined;
  std::vector<int> train_views, val_views;  // indices into views.frames
  RefineViews views;
  std::array<float, 3> background{};
  double psnr_before = 0, psnr_after = 0;  // held-out frames, working resolution
  double psnr_aligned = 0;                 // after the multi-view alignment (when it ran)
  MultiViewAlignResult alignment;
  double train_loss_before = 0, train_loss_after = 0;
  int steps = 0, best_step = 0;
  PlaneMlpFit mlp_fit;       // with options.mlp: how well the MLPs reproduce the initial radii and texture
  double psnr_mlp_init = 0;  // and the held-out PSNR of that fit
};

// `aligned` is in the scene's z-up world. Throws Error naming the scene on bad options or no usable plane.
RefineResult refine_planes(vk::Context& ctx, const Scene& scene, const PlaneSet& aligned,
                           const RefineOptions& options, std::ostream& progress);

// Renders the views `which` with the given parameters: (V, H, W, 3) floats.
std::vector<float> render_views(vk::Context& ctx, const RefineViews& views, const std::vector<int>& which,
                                const PlaneParams& params, const std::array<float, 3>& background, float tau,
                                float depth_softness = 0.0f);

// 10 log10(1 / MSE) over all values (colours in [0, 1]).
double psnr(const std::vector<float>& a, const std::vector<float>& b);

}  // namespace uniplane::host
