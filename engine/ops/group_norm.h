// Group normalisation of per-voxel features x (N, C), C = groups * (C / groups): per group, the mean and
// (biased) variance over all N voxels and the group's channels, then y = xhat * gamma_c + beta_c,
// xhat = (x - mean) / sqrt(var + eps). Chosen over batch norm because a training batch is one fragment:
// batch statistics would be one fragment's statistics, and would differ between training and inference
// (running averages); group norm computes the same thing in both. Statistics and parameter gradients are
// summed over fixed 256-row chunks in fixed order (deterministic); variances merge chunk partials with
// Chan et al.'s formula (no sum of squares cancellation).
#pragma once

#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

// stats (groups, 2) receives (mean, 1 / sqrt(var + eps)) per group, for the backward.
void group_norm_forward(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                        int groups, float eps, const Tensor& y, const Tensor& stats);

// What the apply pass adds after the norm, in the same pass: y = relu?(norm(x) + residual), residual
// undefined for none (the residual block's add and the ReLUs that follow every norm in the 3D network).
struct GroupNormEpilogue {
  Tensor residual;  // x's shape, or undefined
  bool relu = false;
};
void group_norm_forward(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                        int groups, float eps, const Tensor& y, const Tensor& stats,
                        const GroupNormEpilogue& epilogue);

struct GroupNormGrads {
  GradOut dx, dgamma, dbeta;  // dgamma and dbeta both or neither
};
void group_norm_backward(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& stats,
                         int groups, const Tensor& dy, const GroupNormGrads& grads);

}  // namespace uniplane::ops
