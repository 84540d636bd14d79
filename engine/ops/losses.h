// Losses as shaders (shaders/loss/), f32, each a forward and a backward function.
//
// A forward is two dispatches: workgroups sum fixed-size chunks (16384 elements, 1024 rows for softmax
// CE) into partials, and one workgroup (shaders/loss/finish) adds those in order. Every sum has a fixed
// order that depends on the shape only, so losses are deterministic. The forward returns a small
// "stats" tensor: element 0 is the loss (loss_value() is that element as a one-element tensor), the
// rest is what the backward needs. A backward takes the upstream gradient of the loss (one element, on
// the GPU, so a weighted sum of losses needs no host round trip) and writes or adds to the input's
// gradient. Targets get no gradient.
#pragma once

#include <cstdint>

#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

inline Tensor loss_value(const Tensor& stats) {
  return stats.slice(0, 1);
}

// mean_i (x_i - t_i)^2 over all elements; x and t have one shape.
Tensor mse_forward(vk::Recorder& rec, const Tensor& x, const Tensor& target);
void mse_backward(vk::Recorder& rec, const Tensor& x, const Tensor& target, const Tensor& dloss,
                  const GradOut& dx);

// mean_i of -[pw t log sigmoid(x) + (1 - t) log(1 - sigmoid(x))], computed stably (torch's
// BCEWithLogitsLoss with a scalar pos_weight); targets in [0, 1].
struct BceOptions {
  float pos_weight = 1.0f;
};
Tensor bce_with_logits_forward(vk::Recorder& rec, const Tensor& logits, const Tensor& target,
                               const BceOptions& options = {});
void bce_with_logits_backward(vk::Recorder& rec, const Tensor& logits, const Tensor& target,
                              const BceOptions& options, const Tensor& dloss, const GradOut& dlogits);

// Softmax cross-entropy of logits (rows x classes) with i32 class targets (rows) and optional per-class
// weights (classes): sum_r w[y_r] (logsumexp(x_r) - x_r[y_r]) / sum_r w[y_r], as torch's
// CrossEntropyLoss(weight=w). Targets outside [0, classes) are ignored.
Tensor softmax_cross_entropy_forward(vk::Recorder& rec, const Tensor& logits, const Tensor& target,
                                     const Tensor& class_weight = {});
void softmax_cross_entropy_backward(vk::Recorder& rec, const Tensor& logits, const Tensor& target,
                                    const Tensor& class_weight, const Tensor& stats, const Tensor& dloss,
                                    const GradOut& dlogits);

// Dice loss of soft masks (rows = masks x n values) against soft targets, as Mask2Former's:
// mean_m 1 - (2 sum q t + s) / (sum q + sum t + s), q = sigmoid(x) when from_logits, else x.
struct DiceOptions {
  bool from_logits = true;
  float smooth = 1.0f;
};
Tensor dice_forward(vk::Recorder& rec, const Tensor& x, const Tensor& target,
                    const DiceOptions& options = {});
void dice_backward(vk::Recorder& rec, const Tensor& x, const Tensor& target, const DiceOptions& options,
                   const Tensor& stats, const Tensor& dloss, const GradOut& dx);

// Cosine distance of row vectors x, t (rows x cols): mean_r 1 − |c_r| (absolute, e.g. plane normals
// whose sign is free) or 1 − c_r, c_r = x_r·t_r / (max(|x_r|, eps) max(|t_r|, eps)) (torch's
// cosine_similarity clamps the norms the same way). Backward: the gradient of c_r is orthogonal to x_r
// (the loss ignores |x_r|); at c_r = 0 the absolute form takes the subgradient 0. The backward is one
// invocation per row and loops over the columns (cols <= 4096).
struct CosineOptions {
  bool absolute = true;
  float eps = 1e-6f;
};
Tensor cosine_distance_forward(vk::Recorder& rec, const Tensor& x, const Tensor& target,
                               const CosineOptions& options = {});
void cosine_distance_backward(vk::Recorder& rec, const Tensor& x, const Tensor& target,
                              const CosineOptions& options, const Tensor& dloss, const GradOut& dx);

// y = wa a + wb b for one-element losses (a weighted total of several losses, chained pairwise).
Tensor weighted_sum_forward(vk::Recorder& rec, const Tensor& a, float wa, const Tensor& b, float wb);
// da (+)= wa dy and db (+)= wb dy; either target may be undefined (not wanted). When a and b are the same
// tensor, pass db undefined and wa + wb as wa.
void weighted_sum_backward(vk::Recorder& rec, const Tensor& dy, float wa, const GradOut& da, float wb,
                           const GradOut& db);

}  // namespace uniplane::ops
