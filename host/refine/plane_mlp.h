// The plane model's neural fields (UniPlane §3.4): per plane a boundary MLP f_b(θ) → r and a colour MLP
// f_c(θ, r) → RGB, evaluated on the device at the rasterizer's fixed sample positions (the K boundary
// angles θ_k = 2πk / K and the T x R texel positions of engine/ops/plane_raster.h), so the rasterizer's
// dL/dradii and dL/dcolours chain through the tape into every MLP weight.
//
// Inputs are Fourier features, not raw θ: (cos kθ, sin kθ), k = 1..F. They are periodic, so f_b and f_c
// have no seam at θ = 0 = 2π (raw θ would put a jump there, and (cos θ, sin θ) alone leaves an MLP to
// build every harmonic from one), and the highest frequency F is a band limit: a smoothness prior on the
// boundary (a boundary of F harmonics cannot follow single-pixel noise) that a plain radius per bin lacks.
// The colour's radial input is s = r / extent in [0, 1] as cos(kπ s), k = 1..F_r: the cosine series of its
// even extension, smooth at both ends (a sine or raw Fourier series in s would pin or jump at s = 0, 1).
//
// Batching: each field is a shared trunk MLP over the features (tanh layers, the same for every plane)
// and a per-plane linear head. Plane i's field is head_i · [trunk(features) | features | 1]: an MLP whose
// hidden layers are shared, whose output layer is the plane's own, with a skip of the input features into
// it (so a plane can hold an exact band-limited Fourier series even where the trunk's basis is poor). The
// trunk runs once over the K (or T·R) sample rows whatever the number of planes, and all planes' heads
// are one GEMM, (P, D) x (rows, D)^T; a per-plane latent code fed to one shared MLP would instead run
// the whole MLP over P·K rows and still need a conditioning layer. The colour trunk emits 3 basis sets per
// texel (one per channel, viewed as rows (texel, channel)), its skip the texel's features in that
// channel's block and a per-channel constant, so the head's output is laid out (P, T, R, 3) as the
// rasterizer reads it, with no transpose.
//
// Initialisation from the detected plane (fit_plane_mlp): the heads by ridge least squares to the plane's
// boundary radii and frame-initialised texture (exact for the given trunk), then Adam on every weight.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "engine/nn/layers.h"
#include "engine/nn/module.h"
#include "engine/nn/tape.h"
#include "engine/tensor.h"
#include "host/refine/plane_params.h"

namespace uniplane::host {

struct PlaneMlpShape {
  int64_t boundary_freqs = 12;  // F of f_b's angle features (2F inputs)
  int64_t colour_freqs = 8;     // F of f_c's angle features
  int64_t radius_freqs = 4;     // F_r of f_c's radial features
  int64_t hidden = 32;          // trunk width
  int64_t layers = 2;           // trunk hidden layers (each tanh)
  int64_t basis = 16;           // trunk outputs per field (per channel for f_c), tanh
};

// The feature rows, row-major: boundary (K, 2F) at θ_k; texels (T·R, 2F_c + F_r) at (θ_t, s_j), row t·R + j.
std::vector<float> boundary_features(int64_t bins, int64_t freqs);
std::vector<float> texel_features(int64_t angles, int64_t rings, int64_t freqs, int64_t radius_freqs);

class PlaneMlp : public nn::Module {
 public:
  // For `planes` planes sampled as `model` says. Materialise before use (materialize(ctx, seed)).
  PlaneMlp(vk::Context& ctx, int64_t planes, const PlaneModelShape& model, const PlaneMlpShape& shape);

  struct Fields {
    Tensor radii;    // (P, K)
    Tensor colours;  // (P, T, R, 3)
  };
  // Records the fields (on the tape when given and training).
  Fields forward(vk::Recorder& rec, nn::Tape* tape) const;
  // The heads' inputs [trunk | skip]: boundary (K, Db), colour (T·R·3, Dc); the fields are head · input^T.
  struct HeadInputs {
    Tensor boundary, colour;
  };
  HeadInputs head_inputs(vk::Recorder& rec, nn::Tape* tape) const;

  int64_t planes() const { return planes_; }
  const PlaneModelShape& model() const { return model_; }
  const PlaneMlpShape& shape() const { return shape_; }
  nn::Mlp& boundary_trunk() const { return *boundary_trunk_; }
  nn::Mlp& colour_trunk() const { return *colour_trunk_; }
  nn::Parameter& boundary_head() const { return *boundary_head_; }  // (P, basis + 2F + 1)
  nn::Parameter& colour_head() const { return *colour_head_; }      // (P, basis + 3 (2F_c + F_r + 1))
  // The constant head inputs beside the trunk's: boundary (K, 2F + 1), colour (T·R·3, 3 (2F_c + F_r + 1)).
  const Tensor& boundary_skip() const { return boundary_skip_; }
  const Tensor& colour_skip() const { return colour_skip_; }

 private:
  int64_t planes_;
  PlaneModelShape model_;
  PlaneMlpShape shape_;
  nn::Mlp* boundary_trunk_;
  nn::Mlp* colour_trunk_;
  nn::Parameter* boundary_head_;
  nn::Parameter* colour_head_;
  Tensor theta_in_, texel_in_, boundary_skip_, colour_skip_;
};

struct PlaneMlpFitOptions {
  int steps = 300;  // Adam steps on every weight after the heads' least squares (0: least squares only)
  double lr = 3e-3;
  double ridge = 1e-4;  // relative to the mean diagonal of the normal equations
};

struct PlaneMlpFit {
  double radius_rms_lsq = 0, radius_rms = 0;  // RMS error of the radii (m) after least squares, after Adam
  double colour_rms_lsq = 0, colour_rms = 0;  // of the texels
};

// Fits `mlp` (materialised) to p's radii and texture: the heads by least squares, then `steps` Adam steps
// on the mean squared error of radii (relative to their mean) and texels.
PlaneMlpFit fit_plane_mlp(vk::Context& ctx, PlaneMlp& mlp, const PlaneParams& p, const PlaneMlpFitOptions& o);

// p's radii and texture replaced by the fields' values (downloaded; no projection).
void read_plane_mlp(vk::Context& ctx, const PlaneMlp& mlp, PlaneParams& p);

}  // namespace uniplane::host
