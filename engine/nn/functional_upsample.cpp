#include "engine/nn/functional_upsample.h"

#include "engine/nn/tape_grads.h"
#include "engine/ops/upsample.h"
#include "engine/util/error.h"

namespace uniplane::nn {

Tensor upsample_nearest2x(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& skip) {
  if (x.rank() != 4)
    throw Error("nn::upsample_nearest2x: '" + x.name() + "' is " + shape_string(x.shape()) +
                ", expected N x H x W x C");
  Tensor y = Tensor::empty(x.context(), {x.dim(0), 2 * x.dim(1), 2 * x.dim(2), x.dim(3)}, DType::f32,
                           x.name() + ".up2");
  ops::upsample_nearest2x(rec, x, skip, y);
  if (!tape) return y;
  const bool wx = tape->requires_grad(x), ws = skip.defined() && tape->requires_grad(skip);
  if (!wx && !ws) return y;
  tape->record("upsample_nearest2x", {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "upsample_nearest2x");
    if (wx) ops::upsample_nearest2x_backward(r, dy, target_of(r, t, x));
    if (ws) accumulate_into(r, t, skip, dy);
  });
  return y;
}

}  // namespace uniplane::nn
