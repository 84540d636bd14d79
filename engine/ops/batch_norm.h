// Batch normalisation over the channels-last axis, f32: x is M x C (any rank, C the last dimension, M the
// product of the others: N H W for images), per channel c
//   y = gamma_c (x - mean_c) / sqrt(var_c + eps) + beta_c.
// Training: mean and (biased) var are the batch statistics over the M rows, and the running statistics
// are updated as torch does (momentum m: new = (1 - m) old + m batch, running_var takes the unbiased
// variance). Inference: the running statistics; the network folds them into the preceding convolution
// instead (batch_norm_fold / fold_batch_norm below), so inference needs no normalisation pass at all.
//
// Why batch norm and not group norm: torchvision's MNASNet (and so PlanarRecon's backbone and its
// ImageNet weights) uses batch norm, and only batch norm folds into the convolution at inference. The
// batch of one fragment is its 9 views, so the statistics average 9 H W samples per channel (10800 at
// the coarsest map of a 640 x 480 fragment), which is plenty in count; what is small is the number of
// *scenes* (one), so the batch statistics are biased towards that room. PlanarRecon trains that way
// (BatchNorm2d in train mode over the 9 views); fine-tuning from ImageNet weights can instead freeze
// the statistics. host/backbone trains with batch statistics and folds the running ones at inference.
//
// Deterministic: per-channel statistics are fixed chunks of >= 64 rows (a chunk's mean and its sum of
// squared deviations, from sums shifted by the chunk's first row) combined in order by the finalisation
// (Chan et al.'s formula), never E[x^2] - E[x]^2. stats (2C: mean, then rstd) is the forward's output that
// the backward reuses.
//
// Fused activation: BatchNormParams::activation is applied to the normalised values in the same pass
// (conv -> BN -> ReLU is one write of the activation), and the backward masks dy by the activation's
// derivative at its recomputed input, so no separate activation pass or tensor exists. A training step
// is three dispatches forward (chunk statistics, finalise, apply) and three backward (chunk sums of dh and
// dh (x - mean), finalise with dgamma / dbeta, dx); the row passes read four channels per invocation
// as rgba32f texels when C % 4 == 0 and every M x C operand's view is aligned for a texel buffer (a
// row range of such a tensor always is on lavapipe), else one channel per invocation from storage
// buffers.
#pragma once

#include <vector>

#include "engine/ops/activation.h"
#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

struct BatchNormParams {
  float eps = 1e-5f;
  float momentum = 0.1f;                     // torch's default; torchvision's MNASNet uses 1 - 0.9997
  Activation activation = Activation::none;  // applied after the normalisation, in the same pass
};

// Training forward, y = act(batch norm of x). running_mean / running_var (C) are updated when defined
// (both or neither); num_batches_tracked (one value), when defined, gets 1 added in the same dispatch.
// stats (2C) receives mean and rstd for the backward. y may not alias x.
void batch_norm_forward_train(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                              const Tensor& running_mean, const Tensor& running_var, const BatchNormParams& p,
                              const Tensor& y, const Tensor& stats,
                              const Tensor& num_batches_tracked = Tensor());

// Inference forward with the running statistics, y = act(batch norm of x).
void batch_norm_forward_eval(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                             const Tensor& running_mean, const Tensor& running_var, const BatchNormParams& p,
                             const Tensor& y);

struct BatchNormGrads {
  GradOut dx, dgamma, dbeta;  // undefined tensors are not computed
};

// Backward of the training forward (batch statistics) with activation act (that forward's
// p.activation): x, gamma, beta the forward's inputs, stats its output, dy the gradient of y.
void batch_norm_backward(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                         const Tensor& stats, const Tensor& dy, Activation act, const BatchNormGrads& grads);

// Folds inference batch norm into the preceding convolution on the GPU, in float (the formula of
// fold_batch_norm below): weight Cout x (anything), bias Cout or undefined (none); folded_weight has
// weight's element count, folded_bias Cout. One dispatch, recorded after whatever wrote the inputs.
void batch_norm_fold(vk::Recorder& rec, const Tensor& weight, const Tensor& bias, const Tensor& gamma,
                     const Tensor& beta, const Tensor& running_mean, const Tensor& running_var, float eps,
                     const Tensor& folded_weight, const Tensor& folded_bias);

// Folds inference batch norm into the preceding convolution on the host: weight is Cout x (anything),
// bias Cout values or empty (none). weight_c *= s_c, bias_c = (bias_c - mean_c) s_c + beta_c with
// s_c = gamma_c / sqrt(var_c + eps), computed in double.
void fold_batch_norm(std::vector<float>& weight, std::vector<float>& bias, const std::vector<float>& gamma,
                     const std::vector<float>& beta, const std::vector<float>& mean,
                     const std::vector<float>& var, float eps);

}  // namespace uniplane::ops
