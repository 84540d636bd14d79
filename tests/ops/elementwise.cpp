// ops::unary and ops::activation / activation_backward in the op harness, on fixed seeds and odd sizes
// (1, 7, 13 * 29, 4099: the vec4 path and its tails).
//
// Tolerances, |got - want| <= atol + rtol |want|:
//  - exact-in-float ops (relu, relu6, neg, abs, square): rtol 1.2e-7 (one rounding of the float result),
//    atol 0; scale_shift: atol 1e-6 (two roundings of values below 10);
//  - transcendentals (exp, log, sqrt, rsqrt, sigmoid, tanh): rtol 2e-6, atol 2e-7 -- about 30 ulp, far
//    below what a wrong formula or a wrong operand gives;
//  - activation backward against central differences of the double forward (h = 1e-6, samples at least
//    0.1 from any kink, so the differences are exact to ~1e-10): atol 5e-7 |dy|, rtol 2e-6 (1 - tanh^2
//    and s (1 - s) cancel near saturation, so the float error there is absolute, about 2 ulp of 1 from
//    the cancellation); tanh atol 5e-7 not scaled by |dy|, since Vulkan bounds tanh only through its
//    sinh / cosh formulation and llvmpipe's is a few ulp off for 2 < |x| < 4, which the cancellation
//    carries over as an error of a few ulp of 1 whatever dy is.
// relu and relu6 get an exact 0 (the kink) at element 3 of the forward. FLOPs per element as the ops
// declare them (a transcendental counts as one; scale_shift and relu6 two; sigmoid three); bytes 8 per
// element forward, 12 backward.
#include <cmath>
#include <string>

#include "engine/ops/elementwise.h"
#include "tests/ops/families.h"
#include "tests/reference/elementwise.h"

namespace uniplane::test {

namespace {

using ops::Activation;
using ops::UnaryOp;

constexpr float kScale = -1.75f, kShift = 0.625f;  // scale_shift's a and b

double unary_flops(UnaryOp op) {
  if (op == UnaryOp::scale_shift || op == UnaryOp::relu6) return 2;
  return op == UnaryOp::sigmoid ? 3 : 1;
}

struct UnaryRange {
  UnaryOp op;
  double lo, hi, atol, rtol;
};

OpCase unary_case(const UnaryRange& u, int64_t n, uint64_t seed) {
  OpCase c;
  c.name = std::string(ops::unary_op_name(u.op)) + "_" + std::to_string(n);
  c.inputs = {{"x", {n}, u.lo, u.hi}};
  c.seed = seed;
  if (n > 4 && (u.op == UnaryOp::relu || u.op == UnaryOp::relu6))
    c.prepare = [](std::vector<std::vector<float>>& x) { x[0][3] = 0.0f; };
  const UnaryOp op = u.op;
  c.forward = [op](vk::Recorder& rec, nn::Tape*, const std::vector<Tensor>& x) {
    const Tensor y = Tensor::empty(x[0].context(), x[0].shape(), DType::f32, "y");
    ops::unary(rec, op, x[0], y, kScale, kShift);
    return std::vector<Tensor>{y};
  };
  c.reference = [op](const HostInputs& x) {
    std::vector<double> y;
    for (double v : x[0]) y.push_back(ref::unary(op, v, kScale, kShift));
    return std::vector<std::vector<double>>{y};
  };
  c.forward_tol = {u.atol, u.rtol};
  c.flops = unary_flops(op) * double(n);
  c.bytes = 8.0 * double(n);
  return c;
}

OpCase activation_case(Activation act, int64_t n, uint64_t seed) {
  OpCase c;
  c.name = std::string("activation_") + ops::activation_name(act) + "_" + std::to_string(n);
  c.inputs = {{"x", {n}, -4, 8}};
  c.seed = seed;
  c.prepare = [](std::vector<std::vector<float>>& x) {  // at least 0.1 from the kinks at 0 and 6
    for (float& v : x[0])
      for (float kink : {0.0f, 6.0f})
        if (std::abs(v - kink) < 0.1f) v = kink + (v < kink ? -0.1f : 0.1f) * 1.5f;
  };
  c.forward = [act](vk::Recorder& rec, nn::Tape*, const std::vector<Tensor>& x) {
    const Tensor y = Tensor::empty(x[0].context(), x[0].shape(), DType::f32, "y");
    ops::activation(rec, act, x[0], y);
    return std::vector<Tensor>{y};
  };
  c.reference = [act](const HostInputs& x) {
    std::vector<double> y;
    for (double v : x[0]) y.push_back(ref::activation(act, v));
    return std::vector<std::vector<double>>{y};
  };
  // Exact (relu, relu6, none) or one transcendental: the unary tolerances above.
  const bool exact = act != Activation::sigmoid && act != Activation::tanh;
  c.forward_tol = exact ? Tolerance{0, 1.2e-7} : Tolerance{2e-7, 2e-6};
  c.flops = unary_flops(act == Activation::none ? UnaryOp::scale_shift : UnaryOp(uint32_t(act))) * double(n);
  c.bytes = 8.0 * double(n);
  c.backward_via = OpCase::Backward::explicit_op;
  c.backward = [act](vk::Recorder& rec, const std::vector<Tensor>& x, const std::vector<Tensor>&,
                     const Tensor& dy) {
    const Tensor dx = Tensor::empty(x[0].context(), x[0].shape(), DType::f32, "dx");
    ops::activation_backward(rec, act, x[0], dy, dx);
    return std::vector<Tensor>{dx};
  };
  c.grad_tol = {5e-7, 2e-6};
  c.grad_tol.atol_times_dy = act != Activation::tanh;
  c.gradient_may_vanish = n == 1;  // one sample may sit where relu is flat
  c.backward_flops = 3.0 * double(n);
  c.backward_bytes = 12.0 * double(n);
  return c;
}

const UnaryRange kUnary[] = {
    {UnaryOp::relu, -4, 4, 0, 1.2e-7},       {UnaryOp::relu6, -3, 9, 0, 1.2e-7},
    {UnaryOp::sigmoid, -30, 30, 2e-7, 2e-6}, {UnaryOp::tanh, -12, 12, 2e-7, 2e-6},
    {UnaryOp::exp, -20, 20, 2e-7, 2e-6},     {UnaryOp::log, 1e-3, 100, 2e-7, 2e-6},
    {UnaryOp::neg, -5, 5, 0, 1.2e-7},        {UnaryOp::abs, -5, 5, 0, 1.2e-7},
    {UnaryOp::sqrt, 0, 100, 2e-7, 2e-6},     {UnaryOp::rsqrt, 1e-3, 100, 2e-7, 2e-6},
    {UnaryOp::square, -5, 5, 0, 1.2e-7},     {UnaryOp::scale_shift, -5, 5, 1e-6, 1.2e-7},
};
const Activation kActivations[] = {Activation::relu, Activation::relu6, Activation::sigmoid, Activation::tanh,
                                   Activation::none};

std::vector<OpCase> test_cases() {
  std::vector<OpCase> out;
  uint64_t seed = 11;
  for (const UnaryRange& u : kUnary)
    for (int64_t n : {1, 7, 13 * 29, 4099}) out.push_back(unary_case(u, n, seed++));
  for (Activation act : kActivations)
    for (int64_t n : {1, 7, 13 * 29}) out.push_back(activation_case(act, n, seed++));
  return out;
}

std::vector<OpCase> bench_cases() {
  return {unary_case(kUnary[4], 1 << 24, 1), activation_case(Activation::sigmoid, 1 << 24, 2)};
}

}  // namespace

OpFamily elementwise_family() {
  return {"elementwise", test_cases, bench_cases};
}

}  // namespace uniplane::test
