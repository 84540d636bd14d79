#include "engine/nn/functional_linear.h"

#include "engine/nn/tape_grads.h"
#include "engine/ops/linear.h"
#include "engine/util/error.h"

namespace uniplane::nn {

Tensor linear(vk::Recorder& rec, Tape* tape, const Tensor& x, const Parameter& weight, const Parameter* bias,
              ops::Activation act) {
  if (!weight.value.defined()) throw Error("linear: parameter '" + weight.name + "' is not materialised");
  Tensor y = Tensor::empty(x.context(), {x.dim(0), weight.shape[0]}, DType::f32, weight.name + ".out");
  const Tensor b = bias ? bias->value : Tensor();
  ops::linear_forward(rec, x, weight.value, b, act, y);
  if (!tape) return y;
  const bool wants_x = tape->requires_grad(x), wants_w = tape->requires_grad(weight.value),
             wants_b = bias && tape->requires_grad(b);
  if (!wants_x && !wants_w && !wants_b) return y;
  const Tensor w = weight.value;
  tape->record("linear " + weight.name, {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "linear");
    ops::LinearGrads g;
    if (wants_x) g.dx = target_of(r, t, x);
    if (wants_w) g.dweight = target_of(r, t, w);
    if (wants_b) g.dbias = target_of(r, t, b);
    Tensor dz;
    if (act != ops::Activation::none || wants_b) dz = Tensor::empty(y.context(), y.shape(), DType::f32, "dz");
    ops::linear_backward(r, x, w, act, y, dy, dz, g);
  });
  return y;
}

}  // namespace uniplane::nn
