// ops::upsample_nearest2x_backward accumulating into its target against the double reference, and the
// shape errors. The forward (with and without the skip), the overwriting backward and the tape wrapper
// against central differences are op-harness cases (tests/ops/upsample.cpp).
//
// Tolerance: the backward sums four floats onto the target (four roundings of values below 5: atol 1e-6).
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "engine/ops/upsample.h"
#include "engine/tensor.h"
#include "engine/vk/recorder.h"
#include "tests/reference/compare.h"
#include "tests/reference/upsample.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::VkTest;

class Upsample : public VkTest {};

std::vector<float> random_vector(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

std::vector<double> to_double(const std::vector<float>& v) {
  return {v.begin(), v.end()};
}

struct Size {
  int64_t n, h, w, c;
};

TEST_F(Upsample, BackwardAccumulatesOntoItsTarget) {
  for (const Size s : {Size{1, 1, 1, 1}, Size{2, 3, 5, 7}, Size{1, 9, 7, 13}}) {
    SCOPED_TRACE(::testing::Message() << s.n << "x" << s.h << "x" << s.w << "x" << s.c);
    const auto dyv = random_vector(size_t(4 * s.n * s.h * s.w * s.c), 21);
    const auto base = random_vector(size_t(s.n * s.h * s.w * s.c), 22);
    const Tensor dy = Tensor::from(ctx(), {s.n, 2 * s.h, 2 * s.w, s.c}, dyv, "dy");
    const Tensor dx = Tensor::from(ctx(), {s.n, s.h, s.w, s.c}, base, "dx");
    vk::Recorder rec(ctx());
    ops::upsample_nearest2x_backward(rec, dy, {dx, true});
    rec.submit_and_wait();
    auto want = ref::upsample_nearest2x_backward(to_double(dyv), s.n, s.h, s.w, s.c);
    for (size_t i = 0; i < want.size(); ++i) want[i] += base[i];
    EXPECT_TRUE(ref::all_close(dx.download<float>(), want, 1e-6, 0));
  }
}

TEST_F(Upsample, RejectsWrongShapes) {
  const Tensor x = Tensor::empty(ctx(), {1, 3, 5, 2}, DType::f32, "x");
  const Tensor bad = Tensor::empty(ctx(), {1, 6, 9, 2}, DType::f32, "bad");
  const Tensor y = Tensor::empty(ctx(), {1, 6, 10, 2}, DType::f32, "y");
  const Tensor flat = Tensor::empty(ctx(), {6, 10, 2}, DType::f32, "flat");
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::upsample_nearest2x(rec, x, Tensor(), bad), Error);
  EXPECT_THROW(ops::upsample_nearest2x(rec, x, bad, y), Error);
  EXPECT_THROW(ops::upsample_nearest2x(rec, flat, Tensor(), y), Error);
  EXPECT_THROW(ops::upsample_nearest2x_backward(rec, bad, {x, false}), Error);
}

}  // namespace
}  // namespace uniplane
