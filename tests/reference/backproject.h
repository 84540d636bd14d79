// Double-precision CPU reference of back-projection (engine/ops/backproject.h), forward and backward,
// written from the formulas (the literal E[f²] - E[f]², the unfolded projection K · (T · p)). It also
// marks voxel-views whose validity a float computation may legitimately decide the other way (the
// projection within `margin_px` of the validity box's border, or z within 1e-9 of 0); tests skip voxels with
// any marked view and check that few are marked.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "engine/ops/backproject.h"

namespace uniplane::ref {

struct BackprojectInput {
  ops::FragmentGrid grid;
  std::vector<std::array<int32_t, 4>> coords;
  int views = 0, height = 0, width = 0, channels = 0;
  std::vector<double> features;  // (V, H, W, C)
  std::vector<ops::BackprojectView> cameras;
  double eps = 1e-6;
  std::optional<std::array<double, 4>> valid_box;  // as ops::BackprojectOptions::valid_box
};

struct BackprojectOutput {
  std::vector<double> mean, std, depth;  // (N, C), (N, C), (N)
  std::vector<double> var;               // (N, C): max(E[f²] - E[f]², 0)
  std::vector<int32_t> count;
  std::vector<uint8_t> ambiguous;  // per voxel
};

BackprojectOutput backproject(const BackprojectInput& in, double margin_px = 1e-3);

// dL/dfeatures (V, H, W, C) for dL/dmean, dL/dstd (N, C).
std::vector<double> backproject_backward(const BackprojectInput& in, const std::vector<double>& grad_mean,
                                         const std::vector<double>& grad_std);

// L = Σ grad_mean · mean + grad_std · std, the loss whose gradient backproject_backward returns.
double backproject_loss(const BackprojectInput& in, const std::vector<double>& grad_mean,
                        const std::vector<double>& grad_std);

}  // namespace uniplane::ref
