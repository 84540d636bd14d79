#include "engine/nn/functional_elementwise.h"

#include <string>

#include "engine/nn/tape_grads.h"
#include "engine/ops/elementwise.h"
#include "engine/util/error.h"

namespace uniplane::nn {

Tensor activation(vk::Recorder& rec, Tape* tape, const Tensor& x, ops::Activation act) {
  const Tensor y =
      Tensor::empty(x.context(), x.shape(), DType::f32, x.name() + "." + ops::activation_name(act));
  ops::activation(rec, act, x, y);
  if (tape && tape->requires_grad(x))
    tape->record(std::string("activation ") + ops::activation_name(act), {y}, [=](vk::Recorder& r, Tape& t) {
      const Tensor dy = upstream(t, y, "activation");
      const ops::GradOut g = target_of(r, t, x);
      if (!g.accumulate) {
        ops::activation_backward(r, act, x, dy, g.tensor);
        return;
      }
      const Tensor dx = Tensor::empty(x.context(), x.shape(), DType::f32, "activation.dx");
      ops::activation_backward(r, act, x, dy, dx);
      ops::add(r, g.tensor, dx, g.tensor);
    });
  return y;
}

Tensor add(vk::Recorder& rec, Tape* tape, const Tensor& a, const Tensor& b) {
  if (a.shape() != b.shape())
    throw Error("nn::add: '" + a.name() + "' " + shape_string(a.shape()) + " and '" + b.name() + "' " +
                shape_string(b.shape()) + " must have one shape");
  Tensor y = Tensor::empty(a.context(), a.shape(), DType::f32, a.name() + "+");
  ops::add(rec, a, b, y);
  if (!tape) return y;
  const bool wa = tape->requires_grad(a), wb = tape->requires_grad(b);
  if (!wa && !wb) return y;
  tape->record("add", {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "add");
    if (wa) accumulate_into(r, t, a, dy);
    if (wb) accumulate_into(r, t, b, dy);
  });
  return y;
}

}  // namespace uniplane::nn
