// Layer normalisation over the last dimension: x (..., C) viewed as rows of C channels, per row
//   v = x (+ residual),  mean = sum_c v / C,  var = sum_c (v - mean)^2 / C (biased, as torch),
//   y = (v - mean) * rstd * gamma_c + beta_c,  rstd = 1 / sqrt(var + eps).
// The residual form is the decoder's post-norm LayerNorm(x + residual) in the same passes (x + residual is
// recomputed where needed, never stored). forward saves mean and rstd per row, (rows) f32 each.
//
// Passes (shaders/layer_norm): forward: one invocation per row (mean, deviations, apply). backward: one
// invocation per row for dx (and dresidual); for dgamma / dbeta, per-(256-row chunk, channel) partials,
// then a per-channel sum over the chunks in fixed order (deterministic, no atomics).
// Layout: every tensor is read and written as texel buffers, 4 floats per texel where C % 4 == 0 and all
// views start at 16-byte offsets, else 1 float per texel; like every bound view, each must start at a
// multiple of the device's minTexelBufferOffsetAlignment (the recorder checks). Limits: C >= 1; rows * C
// below 2^31 and within the device's texel-buffer limit (in texels); rows / 256 and 3 C / texel width within
// llvmpipe's loop limit. Rows == 0 is allowed (nothing to do; parameter gradients then get 0 / nothing
// added).
#pragma once

#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

struct LayerNormStats {
  Tensor mean, rstd;  // (rows) f32 each
};
// Allocates the statistics for x's rows.
LayerNormStats layer_norm_stats(const Tensor& x);

// y: x's shape. residual: x's shape, or undefined for the plain norm. gamma, beta: C values.
void layer_norm_forward(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                        float eps, const Tensor& y, const LayerNormStats& stats, const Tensor& residual = {});

// Any subset of the gradients (undefined tensors are not computed). dresidual only with a residual; its
// value is dx's (d(x + residual) is routed to both). dx and dresidual must not be the same elements.
struct LayerNormGrads {
  GradOut dx, dresidual, dgamma, dbeta;
};
void layer_norm_backward(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const LayerNormStats& stats,
                         const Tensor& dy, const LayerNormGrads& grads, const Tensor& residual = {});

}  // namespace uniplane::ops
