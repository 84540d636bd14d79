// ops::reduce_rows in the op harness, with each row formulation forced (lane per row; subgroup per row,
// which lavapipe must support) and the automatic choice, on odd shapes (cols = 1, primes, 100003).
//
// Tolerances: max is exact (0). sum and mean: |got - want| <= 2e-6 * sum_j |x_ij| (+ 1e-30; over cols
// for the mean), i.e. about 30 float roundings of the row's magnitude; a dropped, repeated or misaligned
// element moves the result by about one |x_ij| ~ 0.5, orders of magnitude more for every tested width.
// FLOPs one per element; bytes 4 per element and per row.
#include <string>

#include "engine/ops/reduce.h"
#include "tests/ops/families.h"
#include "tests/reference/reduce.h"

namespace uniplane::test {

namespace {

using ops::Reduce;
using ops::RowKernel;

OpCase reduce_case(Reduce op, const Shape& shape, RowKernel k, uint64_t seed) {
  const int64_t cols = shape.back(), rows = shape_numel(shape) / cols;
  OpCase c;
  c.name = std::string(ops::reduce_name(op)) + "_" + shape_string(shape) + "_" + ops::row_kernel_name(k);
  c.inputs = {{"x", shape, -1, 1}};
  c.seed = seed;
  if (k == RowKernel::subgroup)
    c.supported = [](vk::Context& ctx) {
      return ctx.caps().is_lavapipe() || ops::subgroup_rows_supported(ctx.caps());
    };
  c.forward = [op, k](vk::Recorder& rec, nn::Tape*, const std::vector<Tensor>& x) {
    const Shape s = x[0].shape();
    const Tensor y = Tensor::empty(x[0].context(), Shape(s.begin(), s.end() - 1), DType::f32, "y");
    ops::reduce_rows(rec, op, x[0], y, k);
    return std::vector<Tensor>{y};
  };
  const auto as_float = [](const std::vector<double>& v) { return std::vector<float>(v.begin(), v.end()); };
  c.reference = [op, rows, cols, as_float](const HostInputs& x) {
    return std::vector<std::vector<double>>{ref::reduce_rows(op, as_float(x[0]), rows, cols)};
  };
  c.forward_tol = {op == Reduce::max ? 0.0 : 1e-30, op == Reduce::max ? 0.0 : 2e-6};
  c.forward_tol.scale = [op, rows, cols, as_float](const HostInputs& x) {
    auto s = ref::abs_sum_rows(as_float(x[0]), rows, cols);
    if (op == Reduce::mean)
      for (double& v : s) v /= double(cols);
    return s;
  };
  c.flops = double(rows * cols);
  c.bytes = 4.0 * double(rows * cols + rows);
  return c;
}

std::vector<OpCase> test_cases() {
  const std::vector<Shape> shapes = {{1},    {1, 1},    {7, 1},  {1, 7},   {13, 29},    {3, 5, 7},
                                     {5, 4}, {300, 33}, {2, 64}, {9, 129}, {2, 100000}, {1, 100003}};
  std::vector<OpCase> out;
  uint64_t seed = 41;
  for (const Shape& s : shapes)
    for (RowKernel k : {RowKernel::automatic, RowKernel::lane, RowKernel::subgroup})
      for (Reduce op : {Reduce::sum, Reduce::max, Reduce::mean}) out.push_back(reduce_case(op, s, k, seed++));
  return out;
}

std::vector<OpCase> bench_cases() {
  return {reduce_case(Reduce::sum, {4096, 4096}, RowKernel::automatic, 1),
          reduce_case(Reduce::max, {64, 262144}, RowKernel::automatic, 2)};
}

}  // namespace

OpFamily reduce_family() {
  return {"reduce", test_cases, bench_cases};
}

}  // namespace uniplane::test
