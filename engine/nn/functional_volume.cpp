#include "engine/nn/functional_volume.h"

#include "engine/nn/tape_grads.h"
#include "engine/ops/level_input.h"
#include "engine/ops/volume.h"
#include "engine/util/error.h"

namespace uniplane::nn {

Tensor level_input(vk::Recorder& rec, Tape* tape, const Tensor& parent, const ops::BackprojectResult& bp) {
  const Tensor y = ops::level_input(rec, parent, bp);
  if (!tape || y.dim(0) == 0) return y;
  const bool wants_parent = parent.defined() && tape->requires_grad(parent);
  const bool wants_mean = tape->requires_grad(bp.mean), wants_std = tape->requires_grad(bp.std);
  if (!wants_parent && !wants_mean && !wants_std) return y;
  tape->record("level_input", {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "level_input");
    // Gradients nobody wants go to scratch (level_input_backward writes all three).
    const auto target = [&](bool wanted, const Tensor& x) -> ops::GradOut {
      if (wanted) return target_of(r, t, x);
      return {Tensor::empty(x.context(), x.shape(), DType::f32, "level_input.unused_grad"), false};
    };
    const ops::GradOut dp = parent.defined() ? target(wants_parent, parent) : ops::GradOut{};
    ops::level_input_backward(r, dy, dp, target(wants_mean, bp.mean), target(wants_std, bp.std));
  });
  return y;
}

Tensor repeat_children(vk::Recorder& rec, Tape* tape, const Tensor& parent) {
  if (!parent.defined() || parent.rank() != 2)
    throw Error("nn::repeat_children: the parent rows must be (M, C)");
  const Tensor child =
      Tensor::empty(parent.context(), {8 * parent.dim(0), parent.dim(1)}, DType::f32, "inherited_features");
  ops::repeat_children(rec, parent, child);
  if (!tape || !tape->requires_grad(parent) || parent.numel() == 0) return child;
  tape->record("repeat_children", {child}, [=](vk::Recorder& r, Tape& t) {
    ops::repeat_children_backward(r, upstream(t, child, "repeat_children"), target_of(r, t, parent));
  });
  return child;
}

}  // namespace uniplane::nn
