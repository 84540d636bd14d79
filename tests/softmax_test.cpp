// ops::softmax_rows / ops::softmax_rows_backward against the double-precision reference, with both row
// formulations forced (lane per row; subgroup per row where supported): the backward against the analytic
// reference on odd shapes (cols = 1, primes, 100003, rank 3), rows shifted by +-1000 (stability), a
// sliced view, rows past llvmpipe's loop limit. The forward on odd shapes, the backward against central
// differences and the declared FLOPs and bytes are op-harness cases (tests/ops/softmax.cpp).
//
// Tolerances (y in (0, 1], so stated relative to y):
//  - forward: |y - ref| <= (1e-5 + 2e-7 sqrt(cols)) ref + 1e-12. Vulkan allows exp 3 + 2|x| ulp
//    (|x - max| <= 16 here: ~2e-6), and the float sum of cols positive terms in a few accumulators
//    drifts like sqrt(cols) roundings. Dropping one term of a row moves its y by at least y_min/sum,
//    >= 1e-4 relative for every tested width whenever the dropped term is the largest.
//  - backward: |dx - ref| <= (4e-6 + 2e-7 sqrt(cols)) y + 1e-12: the dot product sum_j dy_j y_j has
//    |dy| <= 1 and sum y = 1, so its rounding error is that of a unit-scale sum.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "engine/ops/softmax.h"
#include "engine/tensor.h"
#include "tests/reference/softmax.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using ops::RowKernel;
using test::VkTest;

class Softmax : public VkTest {
 protected:
  std::vector<RowKernel> kernels() {
    std::vector<RowKernel> k = {RowKernel::automatic, RowKernel::lane};
    if (ctx().caps().is_lavapipe()) {
      EXPECT_TRUE(ops::subgroup_rows_supported(ctx().caps()));
    }
    if (ops::subgroup_rows_supported(ctx().caps())) k.push_back(RowKernel::subgroup);
    return k;
  }
  // False where the lane kernel (one invocation walking a row `passes` times) would exceed the
  // device's loop limit: the op must refuse it rather than return a truncated row.
  bool lane_fits(RowKernel k, int64_t cols, int64_t passes) {
    return k != RowKernel::lane || uint64_t(passes * cols + 64) <= ops::loop_iteration_limit(ctx().caps());
  }
};

std::vector<float> random_vector(size_t n, std::mt19937& rng, float lo, float hi) {
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

// |got_i - want_i| <= rel * scale_i + 1e-12 for all i; reports the first failure.
::testing::AssertionResult close_rel(const std::vector<float>& got, const std::vector<double>& want,
                                     const std::vector<double>& scale, double rel) {
  if (got.size() != want.size())
    return ::testing::AssertionFailure() << "size " << got.size() << " vs " << want.size();
  for (size_t i = 0; i < got.size(); ++i) {
    const double err = std::abs(double(got[i]) - want[i]);
    if (!(err <= rel * std::abs(scale[i]) + 1e-12))
      return ::testing::AssertionFailure()
             << "element " << i << ": got " << got[i] << ", want " << want[i] << " (error " << err
             << ", tolerance " << rel * std::abs(scale[i]) << ")";
  }
  return ::testing::AssertionSuccess();
}

double forward_rel(int64_t cols) {
  return 1e-5 + 2e-7 * std::sqrt(double(cols));
}
double backward_rel(int64_t cols) {
  return 4e-6 + 2e-7 * std::sqrt(double(cols));
}

const std::vector<Shape>& odd_shapes() {
  static const std::vector<Shape> shapes = {{1},    {1, 1},    {7, 1},  {1, 7},   {13, 29},   {3, 5, 7},
                                            {5, 4}, {300, 33}, {2, 64}, {9, 129}, {1, 100003}};
  return shapes;
}

TEST_F(Softmax, ForwardIsStableForLargeMagnitudes) {
  // exp(+-1000) over- or underflows float: only a max-shifted formulation gives finite, exact rows.
  std::mt19937 rng(52);
  const int64_t rows = 6, cols = 37;
  auto x = random_vector(size_t(rows * cols), rng, -8, 8);
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < cols; ++c) x[size_t(r * cols + c)] += r % 2 ? -1000.0f : 1000.0f;
  Tensor tx = Tensor::from(ctx(), {rows, cols}, x, "x");
  const auto want = ref::softmax_rows(x, rows, cols);
  for (RowKernel k : kernels()) {
    SCOPED_TRACE(ops::row_kernel_name(k));
    Tensor ty = Tensor::empty(ctx(), {rows, cols}, DType::f32, "y");
    vk::Recorder rec(ctx());
    ops::softmax_rows(rec, tx, ty, k);
    rec.submit_and_wait();
    EXPECT_TRUE(close_rel(ty.download<float>(), want, want, forward_rel(cols)));
  }
}

TEST_F(Softmax, RowsPastTheLoopLimit) {
  // 300007 elements: 900k iterations for one invocation walking the row three times, past llvmpipe's
  // 65535; the automatic choice (a subgroup per row, 3 * 9376 iterations per lane) must be exact.
  std::mt19937 rng(56);
  const int64_t cols = 300007;
  const auto x = random_vector(size_t(cols), rng, -8, 8);
  const auto dy = random_vector(size_t(cols), rng, -1, 1);
  Tensor tx = Tensor::from(ctx(), {1, cols}, x, "x"), tdy = Tensor::from(ctx(), {1, cols}, dy, "dy");
  Tensor ty = Tensor::empty(ctx(), {1, cols}, DType::f32, "y"),
         tdx = Tensor::empty(ctx(), {1, cols}, DType::f32, "dx");
  vk::Recorder rec(ctx());
  ops::softmax_rows(rec, tx, ty);
  ops::softmax_rows_backward(rec, ty, tdy, tdx);
  rec.submit_and_wait();
  const auto want = ref::softmax_rows(x, 1, cols);
  const auto y = ty.download<float>();
  EXPECT_TRUE(close_rel(y, want, want, forward_rel(cols)));
  EXPECT_TRUE(close_rel(tdx.download<float>(), ref::softmax_rows_backward(y, dy, 1, cols),
                        std::vector<double>(y.begin(), y.end()), backward_rel(cols)));
  if (ctx().caps().is_lavapipe()) {
    EXPECT_THROW(ops::softmax_rows(rec, tx, ty, RowKernel::lane), Error);
  }
  // The widest harness row (tests/ops/softmax.cpp) is refused too where it does not fit.
  if (!lane_fits(RowKernel::lane, 100003, 3)) {
    Tensor wx = Tensor::empty(ctx(), {1, 100003}, DType::f32, "wide x"),
           wy = Tensor::empty(ctx(), {1, 100003}, DType::f32, "wide y");
    EXPECT_THROW(ops::softmax_rows(rec, wx, wy, RowKernel::lane), Error);
  }
}

TEST_F(Softmax, SlicedViewRows) {
  // Rows 4.. of a (12, 64) tensor: the views start 1 KiB into their buffers.
  std::mt19937 rng(53);
  const int64_t rows = 12, cols = 64;
  const auto x = random_vector(size_t(rows * cols), rng, -4, 4);
  const auto dy = random_vector(size_t(rows * cols), rng, -1, 1);
  Tensor tx = Tensor::from(ctx(), {rows, cols}, x, "x"), tdy = Tensor::from(ctx(), {rows, cols}, dy, "dy");
  const std::vector<float> xt(x.begin() + 4 * cols, x.end()), dyt(dy.begin() + 4 * cols, dy.end());
  const auto want = ref::softmax_rows(xt, rows - 4, cols);
  for (RowKernel k : kernels()) {
    SCOPED_TRACE(ops::row_kernel_name(k));
    Tensor ty = Tensor::empty(ctx(), {rows, cols}, DType::f32, "y");
    Tensor tdx = Tensor::empty(ctx(), {rows, cols}, DType::f32, "dx");
    vk::Recorder rec(ctx());
    ops::softmax_rows(rec, tx.slice(4, rows), ty.slice(4, rows), k);
    ops::softmax_rows_backward(rec, ty.slice(4, rows), tdy.slice(4, rows), tdx.slice(4, rows), k);
    rec.submit_and_wait();
    const auto y = ty.download<float>();
    const std::vector<float> yt(y.begin() + 4 * cols, y.end());
    EXPECT_TRUE(close_rel(yt, want, want, forward_rel(cols)));
    const auto dx = tdx.download<float>();
    EXPECT_TRUE(close_rel(std::vector<float>(dx.begin() + 4 * cols, dx.end()),
                          ref::softmax_rows_backward(yt, dyt, rows - 4, cols),
                          std::vector<double>(yt.begin(), yt.end()), backward_rel(cols)));
  }
}

TEST_F(Softmax, BackwardMatchesReference) {
  std::mt19937 rng(54);
  for (const Shape& shape : odd_shapes()) {
    const int64_t cols = shape.back(), rows = shape_numel(shape) / cols;
    const auto x = random_vector(size_t(rows * cols), rng, -8, 8);
    const auto yd = ref::softmax_rows(x, rows, cols);
    const std::vector<float> y(yd.begin(), yd.end());
    const auto dy = random_vector(y.size(), rng, -1, 1);
    Tensor ty = Tensor::from(ctx(), shape, y, "y"), tdy = Tensor::from(ctx(), shape, dy, "dy");
    const auto want = ref::softmax_rows_backward(y, dy, rows, cols);
    for (RowKernel k : kernels()) {
      SCOPED_TRACE(shape_string(shape) + " " + ops::row_kernel_name(k));
      Tensor tdx = Tensor::empty(ctx(), shape, DType::f32, "dx");
      vk::Recorder rec(ctx());
      if (!lane_fits(k, cols, 2)) {
        EXPECT_THROW(ops::softmax_rows_backward(rec, ty, tdy, tdx, k), Error);
        continue;
      }
      ops::softmax_rows_backward(rec, ty, tdy, tdx, k);
      rec.submit_and_wait();
      EXPECT_TRUE(close_rel(tdx.download<float>(), want, yd, backward_rel(cols)));
    }
  }
}

TEST_F(Softmax, RejectsBadArguments) {
  Tensor x = Tensor::empty(ctx(), {4, 6}, DType::f32, "x");
  Tensor y_wrong = Tensor::empty(ctx(), {4, 5}, DType::f32, "y_wrong");
  Tensor y_int = Tensor::empty(ctx(), {4, 6}, DType::i32, "y_int");
  Tensor y = Tensor::empty(ctx(), {4, 6}, DType::f32, "y");
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::softmax_rows(rec, x, y_wrong), Error);
  EXPECT_THROW(ops::softmax_rows(rec, x, y_int), Error);
  EXPECT_THROW(ops::softmax_rows(rec, x, x), Error);  // in place is not supported
  EXPECT_THROW(ops::softmax_rows_backward(rec, x, y_wrong, y), Error);
  EXPECT_THROW(ops::softmax_rows_backward(rec, x, y, y), Error);  // dx overlaps dy
  if (!ops::subgroup_rows_supported(ctx().caps())) {
    EXPECT_THROW(ops::softmax_rows(rec, x, y, RowKernel::subgroup), Error);
  }
}

}  // namespace
}  // namespace uniplane
