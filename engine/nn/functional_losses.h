// Tape-aware losses (engine/ops/losses.h). Each wrapper keeps the `_loss` suffix of its loss (nn::mse_loss
// wraps ops::mse_forward / mse_backward); weighted_sum combines two losses.
#pragma once

#include "engine/nn/tape.h"
#include "engine/ops/losses.h"
#include "engine/tensor.h"

namespace uniplane::nn {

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
