#include "engine/nn/tape_grads.h"

#include <string>

#include "engine/util/error.h"

namespace uniplane::nn {

ops::GradOut target_of(vk::Recorder& rec, Tape& tape, const Tensor& t) {
  Tape::GradTarget g = tape.grad_target(rec, t);
  return {g.tensor, g.accumulate};
}

const Tensor& upstream(const Tape& tape, const Tensor& y, const char* op) {
  const Tensor* g = tape.find_grad(y);
  if (!g) throw Error(std::string("tape: ") + op + " backward ran without a gradient for its output");
  return *g;
}

}  // namespace uniplane::nn
