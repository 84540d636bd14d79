#include "engine/nn/functional_losses.h"

#include "engine/nn/tape_grads.h"
#include "engine/ops/aliasing.h"
#include "engine/ops/losses.h"

namespace uniplane::nn {

Tensor mse_loss(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& target) {
  const Tensor loss = ops::loss_value(ops::mse_forward(rec, x, target));
  if (tape && tape->requires_grad(x))
    tape->record("mse", {loss}, [=](vk::Recorder& r, Tape& t) {
      ops::mse_backward(r, x, target, upstream(t, loss, "mse"), target_of(r, t, x));
    });
  return loss;
}

Tensor bce_with_logits_loss(vk::Recorder& rec, Tape* tape, const Tensor& logits, const Tensor& target,
                            const ops::BceOptions& options) {
  const Tensor loss = ops::loss_value(ops::bce_with_logits_forward(rec, logits, target, options));
  if (tape && tape->requires_grad(logits))
    tape->record("bce_with_logits", {loss}, [=](vk::Recorder& r, Tape& t) {
      ops::bce_with_logits_backward(r, logits, target, options, upstream(t, loss, "bce_with_logits"),
                                    target_of(r, t, logits));
    });
  return loss;
}

Tensor softmax_cross_entropy_loss(vk::Recorder& rec, Tape* tape, const Tensor& logits, const Tensor& target,
                                  const Tensor& class_weight) {
  const Tensor stats = ops::softmax_cross_entropy_forward(rec, logits, target, class_weight);
  const Tensor loss = ops::loss_value(stats);
  if (tape && tape->requires_grad(logits))
    tape->record("softmax_cross_entropy", {loss}, [=](vk::Recorder& r, Tape& t) {
      ops::softmax_cross_entropy_backward(r, logits, target, class_weight, stats,
                                          upstream(t, loss, "softmax_cross_entropy"),
                                          target_of(r, t, logits));
    });
  return loss;
}

Tensor dice_loss(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& target,
                 const ops::DiceOptions& options) {
  const Tensor stats = ops::dice_forward(rec, x, target, options);
  const Tensor loss = ops::loss_value(stats);
  if (tape && tape->requires_grad(x))
    tape->record("dice", {loss}, [=](vk::Recorder& r, Tape& t) {
      ops::dice_backward(r, x, target, options, stats, upstream(t, loss, "dice"), target_of(r, t, x));
    });
  return loss;
}

Tensor cosine_distance_loss(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& target,
                            const ops::CosineOptions& options) {
  const Tensor stats = ops::cosine_distance_forward(rec, x, target, options);
  const Tensor loss = ops::loss_value(stats);
  if (tape && tape->requires_grad(x))
    tape->record("cosine_distance", {loss}, [=](vk::Recorder& r, Tape& t) {
      ops::cosine_distance_backward(r, x, target, options, upstream(t, loss, "cosine_distance"),
                                    target_of(r, t, x));
    });
  return loss;
}

Tensor weighted_sum(vk::Recorder& rec, Tape* tape, const Tensor& a, float wa, const Tensor& b, float wb) {
  const Tensor y = ops::weighted_sum_forward(rec, a, wa, b, wb);
  if (!tape) return y;
  const bool wants_a = tape->requires_grad(a), wants_b = tape->requires_grad(b);
  if (!wants_a && !wants_b) return y;
  tape->record("weighted_sum", {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "weighted_sum");
    if (ops::same_elements(a, b)) {
      ops::weighted_sum_backward(r, dy, wa + wb, target_of(r, t, a), 0.0f, {});
      return;
    }
    const ops::GradOut ga = wants_a ? target_of(r, t, a) : ops::GradOut{};
    const ops::GradOut gb = wants_b ? target_of(r, t, b) : ops::GradOut{};
    ops::weighted_sum_backward(r, dy, wa, ga, wb, gb);
  });
  return y;
}

}  // namespace uniplane::nn
