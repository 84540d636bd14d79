#include "engine/nn/functional_conv2d.h"

#include <string>

#include "engine/nn/tape_grads.h"
#include "engine/util/error.h"

namespace uniplane::nn {

Tensor conv2d(vk::Recorder& rec, Tape* tape, const Tensor& x, const Parameter& weight, const Parameter* bias,
              const ops::Conv2dParams& params) {
  if (!weight.value.defined()) throw Error("conv2d: parameter '" + weight.name + "' is not materialised");
  if (x.rank() != 4 || weight.value.rank() != 4)
    throw Error("conv2d: x " + shape_string(x.shape()) + " and weight '" + weight.name + "' " +
                shape_string(weight.value.shape()) + " must be rank 4 (NHWC, Cout x k x k x Cin/groups)");
  const int64_t ho = ops::conv2d_output_size(x.dim(1), params),
                wo = ops::conv2d_output_size(x.dim(2), params);
  Tensor y =
      Tensor::empty(x.context(), {x.dim(0), ho, wo, weight.value.dim(0)}, DType::f32, weight.name + ".out");
  const Tensor b = bias ? bias->value : Tensor();
  ops::conv2d_forward(rec, x, weight.value, b, params, y);
  if (!tape) return y;
  const bool wants_x = tape->requires_grad(x), wants_w = tape->requires_grad(weight.value),
             wants_b = bias && tape->requires_grad(b);
  if (!wants_x && !wants_w && !wants_b) return y;
  const Tensor w = weight.value;
  tape->record("conv2d " + weight.name, {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "conv2d");
    ops::Conv2dGrads g;
    if (wants_x) g.dx = target_of(r, t, x);
    if (wants_w) g.dweight = target_of(r, t, w);
    if (wants_b) g.dbias = target_of(r, t, b);
    ops::conv2d_backward(r, x, w, params, y, dy, g);
  });
  return y;
}

}  // namespace uniplane::nn
