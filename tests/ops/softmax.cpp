// ops::softmax_rows / softmax_rows_backward in the op harness, with each row formulation forced (lane per
// row; subgroup per row, which lavapipe must support) and the automatic choice, on odd shapes (cols = 1,
// primes, 100003, rank 3), x in [-8, 8].
//
// Tolerances (y in (0, 1], so stated relative to y):
//  - forward: |y - ref| <= (1e-5 + 2e-7 sqrt(cols)) ref + 1e-12. Vulkan allows exp 3 + 2|x| ulp
//    (|x - max| <= 16 here: ~2e-6), and the float sum of cols positive terms in a few accumulators
//    drifts like sqrt(cols) roundings. Dropping one term of a row moves its y by at least y_min/sum,
//    >= 1e-4 relative for every tested width whenever the dropped term is the largest.
//  - backward against central differences of the double forward (h = 1e-6):
//    |dx - fd| <= (4e-6 + 2e-7 sqrt(cols)) y + 1e-9: the dot product sum_j dy_j y_j has |dy| <= 1 and
//    sum y = 1, so its rounding error is that of a unit-scale sum; 1e-9 covers the differences' own
//    rounding (~1e-16 / h per unit of loss).
// The lane kernel refuses rows past the device's loop limit (tests/softmax_test.cpp checks that): its
// cases run only where the row fits. FLOPs 5 and 4 per element, bytes 8 and 12 (each tensor once).
#include <cmath>
#include <string>

#include "engine/ops/softmax.h"
#include "tests/ops/families.h"
#include "tests/reference/softmax.h"

namespace uniplane::test {

namespace {

using ops::RowKernel;

OpCase softmax_case(const Shape& shape, RowKernel k, uint64_t seed, bool backward) {
  const int64_t cols = shape.back(), rows = shape_numel(shape) / cols;
  const double n = double(shape_numel(shape));
  OpCase c;
  c.name = shape_string(shape) + "_" + ops::row_kernel_name(k);
  c.inputs = {{"x", shape, -8, 8}};
  c.seed = seed;
  if (k == RowKernel::subgroup)
    c.supported = [](vk::Context& ctx) {
      return ctx.caps().is_lavapipe() || ops::subgroup_rows_supported(ctx.caps());
    };
  if (k == RowKernel::lane)  // one invocation walks the row three times forward, twice backward
    c.supported = [cols](vk::Context& ctx) {
      return uint64_t(3 * cols + 64) <= ops::loop_iteration_limit(ctx.caps());
    };
  c.forward = [k](vk::Recorder& rec, nn::Tape*, const std::vector<Tensor>& x) {
    const Tensor y = Tensor::empty(x[0].context(), x[0].shape(), DType::f32, "y");
    ops::softmax_rows(rec, x[0], y, k);
    return std::vector<Tensor>{y};
  };
  c.reference = [rows, cols](const HostInputs& x) {
    return std::vector<std::vector<double>>{ref::softmax_rows(x[0], rows, cols)};
  };
  c.forward_tol = {1e-12, 1e-5 + 2e-7 * std::sqrt(double(cols))};
  c.flops = 5 * n;
  c.bytes = 8 * n;
  if (!backward) return c;
  c.backward_via = OpCase::Backward::explicit_op;
  c.backward = [k](vk::Recorder& rec, const std::vector<Tensor>& x, const std::vector<Tensor>& y,
                   const Tensor& dy) {
    const Tensor dx = Tensor::empty(x[0].context(), x[0].shape(), DType::f32, "dx");
    ops::softmax_rows_backward(rec, y[0], dy, dx, k);
    return std::vector<Tensor>{dx};
  };
  c.grad_tol = {1e-9, 4e-6 + 2e-7 * std::sqrt(double(cols))};
  c.gradient_may_vanish = cols == 1;  // y = 1 whatever x is
  c.grad_tol.scale = [rows, cols](const HostInputs& x) { return ref::softmax_rows(x[0], rows, cols); };
  c.backward_flops = 4 * n;
  c.backward_bytes = 12 * n;
  return c;
}

std::vector<OpCase> test_cases() {
  // Central differences cost O(n^2) reference work: the two largest shapes check the forward only.
  const std::vector<Shape> shapes = {{1},    {1, 1},    {7, 1},  {1, 7},   {13, 29},   {3, 5, 7},
                                     {5, 4}, {300, 33}, {2, 64}, {9, 129}, {1, 100003}};
  std::vector<OpCase> out;
  uint64_t seed = 51;
  for (const Shape& s : shapes)
    for (RowKernel k : {RowKernel::automatic, RowKernel::lane, RowKernel::subgroup})
      out.push_back(softmax_case(s, k, seed++, shape_numel(s) <= 2000));
  return out;
}

std::vector<OpCase> bench_cases() {
  return {softmax_case({1024, 1024}, RowKernel::automatic, 1, true),
          softmax_case({128, 16384}, RowKernel::automatic, 2, true)};
}

}  // namespace

OpFamily softmax_family() {
  return {"softmax", test_cases, bench_cases};
}

}  // namespace uniplane::test
