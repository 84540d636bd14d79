// Tape-aware wrappers over the op families' forward and backward functions. Each runs the forward; when
// `tape` is non-null and an input requires grad, it records a closure that calls the op's backward
// functions with gradient targets from the tape. With tape == nullptr nothing is recorded or allocated
// beyond the forward's own outputs.
#pragma once

#include "engine/nn/parameter.h"
#include "engine/nn/tape.h"
#include "engine/ops/activation.h"
#include "engine/ops/losses.h"
#include "engine/tensor.h"

namespace uniplane::nn {

// y = act(x W^T + b), W out x in; bias may be null. Allocates y (rows x out).
Tensor linear(vk::Recorder& rec, Tape* tape, const Tensor& x, const Parameter& weight, const Parameter* bias,
              ops::Activation act);

// y = act(x), a standalone activation (e.g. after a norm). Allocates y.
Tensor activation(vk::Recorder& rec, Tape* tape, const Tensor& x, ops::Activation act);

// Losses: return the one-element loss (a view of the forward's stats). Targets get no gradient.
Tensor mse_loss(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& target);
Tensor bce_with_logits_loss(vk::Recorder& rec, Tape* tape, const Tensor& logits, const Tensor& target,
                            const ops::BceOptions& options = {});
Tensor softmax_cross_entropy_loss(vk::Recorder& rec, Tape* tape, const Tensor& logits, const Tensor& target,
                                  const Tensor& class_weight = {});
Tensor dice_loss(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& target,
                 const ops::DiceOptions& options = {});
// mean_r 1 − |cos(x_r, t_r)| (or 1 − cos) of row vectors (ops::cosine_distance_forward).
Tensor cosine_distance_loss(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& target,
                            const ops::CosineOptions& options = {});

// wa a + wb b of two one-element losses (chain for more terms); a and b may be the same tensor.
Tensor weighted_sum(vk::Recorder& rec, Tape* tape, const Tensor& a, float wa, const Tensor& b, float wb);

}  // namespace uniplane::nn
