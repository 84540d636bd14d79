#include "engine/nn/combine.h"

#include "engine/nn/tape_grads.h"
#include "engine/ops/elementwise.h"
#include "engine/ops/upsample.h"
#include "engine/util/error.h"

namespace uniplane::nn {

namespace {

// grad(t) += dy: the tape's zero-filled gradient of t, then an in-place add.
void accumulate_into(vk::Recorder& rec, Tape& tape, const Tensor& t, const Tensor& dy) {
  const Tensor g = tape.grad(rec, t);
  ops::add(rec, g, dy, g);
}

}  // namespace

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
