// ops::upsample_nearest2x (with and without the fused skip add) and its
// backward in the op harness, on odd sizes (N x H x W x C with 1s and primes),
// plus the tape wrapper nn::upsample_nearest2x, which routes the skip's
// gradient itself.
//
// Tolerances: the forward copies a float (exact) or adds two floats (one
// rounding: rtol 1.2e-7); the backward sums four floats (three roundings of
// values below 4: atol 1e-6). The op is linear, so central differences of the
// double forward (h = 1e-6) are exact to ~1e-9. FLOPs: one per output with a
// skip; three per input element backward. Bytes: x and y (and the skip) once;
// dy and dx once.
#include <string>

#include "engine/nn/functional_upsample.h"
#include "engine/ops/upsample.h"
#include "tests/ops/families.h"
#include "tests/reference/upsample.h"

namespace uniplane::test {

namespace {

enum class Via { forward_only, explicit_op, tape };

OpCase upsample_case(const Shape& s, bool with_skip, Via via, uint64_t seed) {
  const int64_t n = s[0], h = s[1], w = s[2], ch = s[3];
  const Shape out{n, 2 * h, 2 * w, ch};
  const double in_n = double(shape_numel(s)), out_n = double(shape_numel(out));
  OpCase c;
  c.name = shape_string(s) + (with_skip ? "_skip" : "") + (via == Via::tape ? "_tape" : "");
  c.inputs = {{"x", s}};
  if (with_skip) c.inputs.push_back({"skip", out, -1, 1, via == Via::tape});
  c.seed = seed;
  c.forward = [with_skip](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& in) {
    const Tensor skip = with_skip ? in[1] : Tensor();
    if (tape) return std::vector<Tensor>{nn::upsample_nearest2x(rec, tape, in[0], skip)};
    const Shape& x = in[0].shape();
    const Tensor y = Tensor::empty(in[0].context(), {x[0], 2 * x[1], 2 * x[2], x[3]}, DType::f32, "y");
    ops::upsample_nearest2x(rec, in[0], skip, y);
    return std::vector<Tensor>{y};
  };
  c.reference = [n, h, w, ch, with_skip](const HostInputs& in) {
    return std::vector<std::vector<double>>{
        ref::upsample_nearest2x(in[0], with_skip ? in[1] : std::vector<double>{}, n, h, w, ch)};
  };
  c.forward_tol = {0, 1.2e-7};
  c.flops = with_skip ? out_n : 0;
  c.bytes = 4.0 * (in_n + out_n + (with_skip ? out_n : 0));
  if (via == Via::forward_only) return c;
  c.grad_tol = {1e-6, 0};
  if (via == Via::tape) {
    c.backward_via = OpCase::Backward::tape;
    return c;
  }
  c.backward_via = OpCase::Backward::explicit_op;
  c.backward = [](vk::Recorder& rec, const std::vector<Tensor>& x, const std::vector<Tensor>&,
                  const Tensor& dy) {
    const Tensor dx = Tensor::empty(x[0].context(), x[0].shape(), DType::f32, "dx");
    ops::upsample_nearest2x_backward(rec, dy, {dx, false});
    return std::vector<Tensor>{dx, Tensor()};
  };
  c.backward_flops = 3.0 * in_n;
  c.backward_bytes = 4.0 * (out_n + in_n);
  return c;
}

std::vector<OpCase> test_cases() {
  std::vector<OpCase> out;
  uint64_t seed = 11;
  for (const Shape& s : {Shape{1, 1, 1, 1}, Shape{2, 3, 5, 7}, Shape{1, 7, 3, 24}, Shape{3, 5, 9, 5}})
    for (const bool with_skip : {false, true})
      out.push_back(upsample_case(s, with_skip, Via::forward_only, seed++));
  for (const Shape& s : {Shape{1, 1, 1, 1}, Shape{2, 3, 5, 7}, Shape{1, 9, 7, 13}, Shape{2, 3, 5, 3}})
    out.push_back(upsample_case(s, false, Via::explicit_op, seed++));
  out.push_back(upsample_case({2, 3, 5, 7}, true, Via::tape, seed++));
  out.push_back(upsample_case({1, 1, 1, 1}, true, Via::tape, seed++));
  return out;
}

std::vector<OpCase> bench_cases() {
  return {upsample_case({1, 60, 80, 64}, true, Via::explicit_op, 1),
          upsample_case({1, 120, 160, 32}, false, Via::explicit_op, 2)};
}

}  // namespace

OpFamily upsample_family() {
  return {"upsample", test_cases, bench_cases};
}

}  // namespace uniplane::test
