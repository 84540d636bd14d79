// ops::reduce_rows / ops::sum_all against the double-precision reference, with both row
// formulations forced (lane per row; subgroup per row where the device supports it): offset rows and
// keepdim outputs, sliced views, repeatability, and the error cases. The odd shapes (cols = 1, primes,
// 100003) of every op and formulation are op-harness cases (tests/ops/reduce.cpp).
//
// Tolerances: max is exact (0). sum and mean: |got - want| <= 2e-6 * sum_j |x_ij| (+ 1e-30), i.e.
// about 30 float roundings of the row's magnitude; a dropped, repeated or misaligned element moves
// the result by about one |x_ij| ~ 0.5, orders of magnitude more for every tested width.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "engine/ops/reduce.h"
#include "engine/tensor.h"
#include "tests/reference/reduce.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using ops::Reduce;
using ops::RowKernel;
using test::VkTest;

class ReduceOps : public VkTest {
 protected:
  std::vector<RowKernel> kernels() {
    std::vector<RowKernel> k = {RowKernel::automatic, RowKernel::lane};
    // lavapipe has shuffles and subgroup size control: the subgroup kernel must not be skipped there.
    if (ctx().caps().is_lavapipe()) {
      EXPECT_TRUE(ops::subgroup_rows_supported(ctx().caps()));
    }
    if (ops::subgroup_rows_supported(ctx().caps())) k.push_back(RowKernel::subgroup);
    return k;
  }
};

std::vector<float> random_vector(size_t n, std::mt19937& rng, float lo, float hi) {
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

void expect_rows(const std::vector<float>& got, const std::vector<double>& want,
                 const std::vector<double>& scale, double rel) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t r = 0; r < got.size(); ++r) ASSERT_NEAR(got[r], want[r], rel * scale[r] + 1e-30) << "row " << r;
}

TEST_F(ReduceOps, OffsetRowsAndKeepdim) {
  // Rows whose start is not 16-byte aligned (cols = 5) with a large common offset, so masking errors
  // and cancellation both show; output with the kept last dimension.
  std::mt19937 rng(42);
  auto x = random_vector(11 * 5, rng, 99, 101);
  Tensor tx = Tensor::from(ctx(), {11, 5}, x, "x");
  for (RowKernel k : kernels()) {
    SCOPED_TRACE(ops::row_kernel_name(k));
    Tensor ty = Tensor::empty(ctx(), {11, 1}, DType::f32, "y");
    vk::Recorder rec(ctx());
    ops::reduce_rows(rec, Reduce::mean, tx, ty, k);
    rec.submit_and_wait();
    expect_rows(ty.download<float>(), ref::reduce_rows(Reduce::mean, x, 11, 5),
                std::vector<double>(11, 100.0), 2e-6);
  }
}

TEST_F(ReduceOps, SlicedViewRows) {
  // A view starting 4 rows into its buffer (256 bytes: aligned for any texel-offset limit), so a kernel
  // that ignores the view's offset reads the wrong rows.
  std::mt19937 rng(45);
  const int64_t cols = 64, rows = 12;
  auto x = random_vector(size_t(rows * cols), rng, -1, 1);
  Tensor tx = Tensor::from(ctx(), {rows, cols}, x, "x");
  Tensor view = tx.slice(4, rows);
  const std::vector<float> tail(x.begin() + 4 * cols, x.end());
  for (RowKernel k : kernels()) {
    for (Reduce op : {Reduce::sum, Reduce::max}) {
      SCOPED_TRACE(std::string(ops::reduce_name(op)) + " " + ops::row_kernel_name(k));
      Tensor ty = Tensor::empty(ctx(), {rows - 4, 1}, DType::f32, "y");
      vk::Recorder rec(ctx());
      ops::reduce_rows(rec, op, view, ty, k);
      rec.submit_and_wait();
      expect_rows(ty.download<float>(), ref::reduce_rows(op, tail, rows - 4, cols),
                  ref::abs_sum_rows(tail, rows - 4, cols), op == Reduce::max ? 0.0 : 2e-6);
    }
  }
}

TEST_F(ReduceOps, SumIsRepeatable) {
  std::mt19937 rng(43);
  auto x = random_vector(3 * 40001, rng, -1, 1);
  Tensor tx = Tensor::from(ctx(), {3, 40001}, x, "x");
  for (RowKernel k : kernels()) {
    Tensor y1 = Tensor::empty(ctx(), {3}, DType::f32, "y1"), y2 = Tensor::empty(ctx(), {3}, DType::f32, "y2");
    vk::Recorder rec(ctx());
    ops::reduce_rows(rec, Reduce::sum, tx, y1, k);
    ops::reduce_rows(rec, Reduce::sum, tx, y2, k);
    rec.submit_and_wait();
    EXPECT_EQ(y1.download<float>(), y2.download<float>()) << ops::row_kernel_name(k);
  }
}

TEST_F(ReduceOps, SumAllMatchesReference) {
  std::mt19937 rng(44);
  for (int64_t n :
       {int64_t(1), int64_t(7), int64_t(16384), int64_t(16385), int64_t(100003), int64_t((1 << 20) + 3)}) {
    const auto x = random_vector(size_t(n), rng, -1, 1);
    Tensor tx = Tensor::from(ctx(), {n}, x, "x");
    for (RowKernel k : kernels()) {
      SCOPED_TRACE("n=" + std::to_string(n) + " " + ops::row_kernel_name(k));
      Tensor ty = Tensor::empty(ctx(), {}, DType::f32, "y");
      vk::Recorder rec(ctx());
      ops::sum_all(rec, tx, ty, k);
      rec.submit_and_wait();
      expect_rows(ty.download<float>(), ref::reduce_rows(Reduce::sum, x, 1, n), ref::abs_sum_rows(x, 1, n),
                  2e-6);
    }
  }
}

TEST_F(ReduceOps, RejectsBadArguments) {
  Tensor x = Tensor::empty(ctx(), {4, 6}, DType::f32, "x");
  Tensor y_wrong = Tensor::empty(ctx(), {6}, DType::f32, "y_wrong");
  Tensor y_int = Tensor::empty(ctx(), {4}, DType::i32, "y_int");
  Tensor empty_rows = Tensor::empty(ctx(), {4, 0}, DType::f32, "empty_rows");
  Tensor y4 = Tensor::empty(ctx(), {4}, DType::f32, "y4");
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::reduce_rows(rec, Reduce::sum, x, y_wrong), Error);
  EXPECT_THROW(ops::reduce_rows(rec, Reduce::sum, x, y_int), Error);
  EXPECT_THROW(ops::reduce_rows(rec, Reduce::max, empty_rows, y4), Error);                  // max of nothing
  EXPECT_THROW(ops::sum_all(rec, x, y4), Error);                                            // not one element
  EXPECT_THROW(ops::reduce_rows(rec, Reduce::sum, x, x.reshape({24}).slice(0, 4)), Error);  // overlaps x
  if (!ops::subgroup_rows_supported(ctx().caps())) {
    EXPECT_THROW(ops::reduce_rows(rec, Reduce::sum, x, y4, RowKernel::subgroup), Error);
  }
}

TEST_F(ReduceOps, EmptyRowsSumToZero) {
  Tensor x = Tensor::empty(ctx(), {3, 0}, DType::f32, "x");
  Tensor y = Tensor::from(ctx(), {3}, std::vector<float>{5, 5, 5}, "y");
  vk::Recorder rec(ctx());
  ops::reduce_rows(rec, Reduce::sum, x, y);
  rec.submit_and_wait();
  EXPECT_EQ(y.download<float>(), (std::vector<float>{0, 0, 0}));
}

}  // namespace
}  // namespace uniplane
