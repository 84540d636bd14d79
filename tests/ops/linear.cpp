// ops::linear_forward (y = act(x W^T + b), one GEMM with the bias and activation in its epilogue) and the
// tape wrapper nn::linear in the op harness, on odd shapes (37 x 19 -> 13, 9 x 7 -> 5) and every
// activation.
//
// Tolerances: forward 1e-5 + 1e-5 |y| (f32 dot products of <= 19 terms); gradients of x, W and b through
// the tape against central differences (h = 1e-6) of the double forward, 1e-5 max|g| + 1e-4 |g|. ReLU
// inputs sit on a kink with probability ~1e-5 per element: the fixed seeds keep them off. FLOPs 2 per
// multiply-add plus one per output for alpha, the bias and the activation each; bytes x, W, y and b once.
#include <string>

#include "engine/nn/functional_linear.h"
#include "engine/nn/parameter.h"
#include "engine/ops/linear.h"
#include "tests/ops/families.h"
#include "tests/reference/linear.h"

namespace uniplane::test {

namespace {

using ops::Activation;

// A parameter over one of the harness's inputs, which the tape tracks as leaves (its gradient stays on the
// tape rather than in a grad view).
nn::Parameter parameter_view(const Tensor& t) {
  nn::Parameter p;
  p.name = t.name();
  p.shape = t.shape();
  p.value = t;
  return p;
}

// Inputs x (rows x in), w (out x in), b (out).
OpCase linear_case(int64_t rows, int64_t in, int64_t out, Activation act, bool gradients, uint64_t seed) {
  OpCase c;
  for (const int64_t d : {rows, in, out}) c.name += std::to_string(d) + "x";
  c.name.back() = '_';
  c.name += ops::activation_name(act);
  c.inputs = {{"x", {rows, in}}, {"w", {out, in}}, {"b", {out}}};
  c.seed = seed;
  c.forward = [act](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& x) {
    if (tape) {
      const nn::Parameter w = parameter_view(x[1]), b = parameter_view(x[2]);
      return std::vector<Tensor>{nn::linear(rec, tape, x[0], w, &b, act)};
    }
    const Tensor y = Tensor::empty(x[0].context(), {x[0].dim(0), x[1].dim(0)}, DType::f32, "y");
    ops::linear_forward(rec, x[0], x[1], x[2], act, y);
    return std::vector<Tensor>{y};
  };
  c.reference = [rows, in, out, act](const HostInputs& x) {
    return std::vector<std::vector<double>>{ref::linear(x[0], rows, x[1], x[2], in, out, act)};
  };
  c.forward_tol = {1e-5, 1e-5};
  const double mn = double(rows * out);
  c.flops = 2.0 * mn * double(in) + mn * (act == Activation::none ? 2 : 3);
  c.bytes = 4.0 * (double(rows * in + out * in) + mn + double(out));
  if (!gradients) return c;
  c.backward_via = OpCase::Backward::tape;
  c.grad_tol = {0, 1e-4, 1e-5};
  return c;
}

const Activation kActivations[] = {Activation::none, Activation::relu, Activation::relu6, Activation::tanh,
                                   Activation::sigmoid};

std::vector<OpCase> test_cases() {
  std::vector<OpCase> out;
  uint64_t seed = 1;
  for (Activation act : kActivations) out.push_back(linear_case(37, 19, 13, act, false, seed++));
  for (Activation act : kActivations) out.push_back(linear_case(9, 7, 5, act, true, seed++));
  return out;
}

std::vector<OpCase> bench_cases() {
  return {linear_case(4096, 256, 256, Activation::relu, false, 1),
          linear_case(16384, 64, 128, Activation::none, false, 2)};
}

}  // namespace

OpFamily linear_family() {
  return {"linear", test_cases, bench_cases};
}

}  // namespace uniplane::test
