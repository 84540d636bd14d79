#include "engine/nn/tape_grads.h"

#include <string>

#include "engine/ops/elementwise.h"
#include "engine/util/error.h"

namespace uniplane::nn {

ops::GradOut target_of(vk::Recorder& rec, Tape& tape, const Tensor& t) {
  return tape.grad_target(rec, t);
}

void accumulate_into(vk::Recorder& rec, Tape& tape, const Tensor& t, const Tensor& dy) {
  const Tensor g = tape.grad(rec, t);
  ops::add(rec, g, dy, g);
}

Tensor upstream(const Tape& tape, const Tensor& y, const char* op) {
  Tensor g = upstream_if_any(tape, y);
  if (!g.defined())
    throw Error(std::string("tape: ") + op + " backward ran without a gradient for its output");
  return g;
}

Tensor upstream_if_any(const Tape& tape, const Tensor& y) {
  const Tensor* g = tape.find_grad(y);
  return g ? g->reshape(y.shape()) : Tensor();
}

}  // namespace uniplane::nn
