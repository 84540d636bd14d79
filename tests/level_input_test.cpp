// Coarse-to-fine level pieces (engine/ops/level_input.h) against the CPU reference: the keep rule on
// random logits and counts (ties at the threshold and at min_views included), the input assembly with and
// without parent features on odd sizes; the seeded random keep of the caps (engine/nn/rng.h);
// argument checks. Results are copies and comparisons, so they must match exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "engine/nn/rng.h"
#include "engine/ops/level_input.h"
#include "engine/tensor.h"
#include "tests/reference/level_input.h"
#include "tests/reference/losses.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::VkTest;

class LevelInput : public VkTest {};

std::vector<float> random_floats(std::mt19937& rng, size_t n) {
  std::uniform_real_distribution<float> u(-2, 2);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

std::vector<int32_t> random_counts(std::mt19937& rng, size_t n) {
  std::uniform_int_distribution<int32_t> u(0, 9);
  std::vector<int32_t> v(n);
  for (int32_t& x : v) x = u(rng);
  return v;
}

TEST_F(LevelInput, KeepMaskMatchesReference) {
  std::mt19937 rng(5);
  for (int64_t n : {1, 37, 1001}) {
    auto logits = random_floats(rng, size_t(n));
    const auto counts = random_counts(rng, size_t(n));
    logits[0] = 0.0f;  // exactly at the threshold: not kept
    for (float threshold : {0.0f, 0.5f}) {
      for (int32_t min_views : {1, 2, 5}) {
        vk::Recorder rec(ctx());
        const Tensor mask = ops::keep_mask(rec, Tensor::from(ctx(), {n}, logits, "logits"),
                                           Tensor::from(ctx(), {n}, counts, "counts"), threshold, min_views);
        rec.submit_and_wait();
        const auto want = ref::keep_mask(logits, counts, threshold, min_views);
        EXPECT_EQ(mask.download<uint32_t>(), want) << "n " << n << " threshold " << threshold;
        if (n > 100) {
          const auto kept = std::count(want.begin(), want.end(), 1u);
          EXPECT_GT(kept, 0);
          EXPECT_LT(kept, n);
        }
      }
    }
  }
}

TEST_F(LevelInput, AssemblyMatchesReference) {
  std::mt19937 rng(7);
  for (int64_t n : {1, 29, 517}) {
    for (int64_t c : {1, 3, 24}) {
      for (int64_t cp : {0, 5, 33}) {
        SCOPED_TRACE("n " + std::to_string(n) + " c " + std::to_string(c) + " cp " + std::to_string(cp));
        const auto parent = random_floats(rng, size_t(n * cp));
        const auto mean = random_floats(rng, size_t(n * c));
        const auto stdev = random_floats(rng, size_t(n * c));
        const auto count = random_counts(rng, size_t(n));
        const auto depth = random_floats(rng, size_t(n));
        ops::BackprojectResult bp{
            Tensor::from(ctx(), {n, c}, mean, "mean"), Tensor::from(ctx(), {n, c}, stdev, "std"),
            Tensor::from(ctx(), {n}, count, "count"), Tensor::from(ctx(), {n}, depth, "depth")};
        const Tensor p = cp > 0 ? Tensor::from(ctx(), {n, cp}, parent, "parent") : Tensor();
        vk::Recorder rec(ctx());
        const Tensor y = ops::level_input(rec, p, bp);
        rec.submit_and_wait();
        ASSERT_EQ(y.shape(), (Shape{n, cp + 2 * c + 2}));
        EXPECT_EQ(y.download<float>(), ref::level_input(parent, cp, mean, stdev, c, count, depth));
      }
    }
  }
}

// The backward splits dy; accumulate adds to the old contents. Central differences of
// L = Σ w ⊙ level_input(...) against the gradient (the op is linear, so they agree to rounding).
TEST_F(LevelInput, BackwardMatchesReferenceAndFiniteDifferences) {
  std::mt19937 rng(9);
  for (int64_t cp : {0, 7}) {
    const int64_t n = 13, c = 3, width = cp + 2 * c + 2;
    SCOPED_TRACE("cp " + std::to_string(cp));
    const auto dy = random_floats(rng, size_t(n * width));
    const auto old_p = random_floats(rng, size_t(n * cp));
    const auto old_m = random_floats(rng, size_t(n * c));
    const auto old_s = random_floats(rng, size_t(n * c));
    for (bool accumulate : {false, true}) {
      const Tensor dp = cp > 0 ? Tensor::from(ctx(), {n, cp}, old_p, "dp") : Tensor();
      const Tensor dm = Tensor::from(ctx(), {n, c}, old_m, "dm");
      const Tensor ds = Tensor::from(ctx(), {n, c}, old_s, "ds");
      vk::Recorder rec(ctx());
      ops::level_input_backward(rec, Tensor::from(ctx(), {n, width}, dy, "dy"), {dp, accumulate},
                                {dm, accumulate}, {ds, !accumulate});
      rec.submit_and_wait();
      std::vector<float> wp, wm, ws;  // the reference: column slices of dy
      for (int64_t v = 0; v < n; ++v) {
        for (int64_t k = 0; k < cp; ++k) wp.push_back(dy[size_t(v * width + k)]);
        for (int64_t k = 0; k < c; ++k) wm.push_back(dy[size_t(v * width + cp + k)]);
        for (int64_t k = 0; k < c; ++k) ws.push_back(dy[size_t(v * width + cp + c + k)]);
      }
      if (accumulate) {
        for (size_t i = 0; i < wp.size(); ++i) wp[i] += old_p[i];
        for (size_t i = 0; i < wm.size(); ++i) wm[i] += old_m[i];
      } else {
        for (size_t i = 0; i < ws.size(); ++i) ws[i] += old_s[i];
      }
      if (cp > 0) {
        EXPECT_EQ(dp.download<float>(), wp);
      }
      EXPECT_EQ(dm.download<float>(), wm);
      EXPECT_EQ(ds.download<float>(), ws);
    }
    // Central differences through the GPU forward, one element of each input.
    const auto parent = random_floats(rng, size_t(n * cp));
    const auto mean = random_floats(rng, size_t(n * c));
    const auto stdev = random_floats(rng, size_t(n * c));
    const auto count = random_counts(rng, size_t(n));
    const auto depth = random_floats(rng, size_t(n));
    auto loss = [&](const std::vector<float>& p, const std::vector<float>& m, const std::vector<float>& s) {
      ops::BackprojectResult bp{Tensor::from(ctx(), {n, c}, m, "mean"), Tensor::from(ctx(), {n, c}, s, "std"),
                                Tensor::from(ctx(), {n}, count, "count"),
                                Tensor::from(ctx(), {n}, depth, "depth")};
      vk::Recorder rec(ctx());
      const Tensor y =
          ops::level_input(rec, cp > 0 ? Tensor::from(ctx(), {n, cp}, p, "parent") : Tensor(), bp);
      rec.submit_and_wait();
      const auto yv = y.download<float>();
      double l = 0;
      for (size_t i = 0; i < yv.size(); ++i) l += double(dy[i]) * yv[i];
      return l;
    };
    const size_t e = 5;  // row 1, channel 2 of mean and std; row 0, channel 5 of parent
    auto fd = [&](std::vector<float> p, std::vector<float> m, std::vector<float> s, int which) {
      std::vector<float>& t = which == 0 ? p : which == 1 ? m : s;
      return ref::central_difference_in_place(t, 1e-2, [&] { return loss(p, m, s); }, {e})[0];
    };
    if (cp > 0) {
      EXPECT_NEAR(fd(parent, mean, stdev, 0), dy[e], 1e-3);
    }
    EXPECT_NEAR(fd(parent, mean, stdev, 1), dy[size_t(1 * width + cp + 2)], 1e-3);
    EXPECT_NEAR(fd(parent, mean, stdev, 2), dy[size_t(1 * width + cp + c + 2)], 1e-3);
  }
}

TEST_F(LevelInput, RejectsBadArguments) {
  vk::Recorder rec(ctx());
  const Tensor logits = Tensor::from(ctx(), {4}, std::vector<float>{1, 2, 3, 4}, "logits");
  const Tensor counts3 = Tensor::from(ctx(), {3}, std::vector<int32_t>{1, 2, 3}, "counts");
  const Tensor countsf = Tensor::from(ctx(), {4}, std::vector<float>{1, 2, 3, 4}, "countsf");
  EXPECT_THROW(ops::keep_mask(rec, logits, counts3), Error);
  EXPECT_THROW(ops::keep_mask(rec, logits, countsf), Error);
  ops::BackprojectResult bp{
      Tensor::empty(ctx(), {4, 2}, DType::f32, "mean"), Tensor::empty(ctx(), {4, 2}, DType::f32, "std"),
      Tensor::empty(ctx(), {4}, DType::i32, "count"), Tensor::empty(ctx(), {4}, DType::f32, "depth")};
  EXPECT_THROW(ops::level_input(rec, Tensor::empty(ctx(), {3, 2}, DType::f32, "parent"), bp), Error);
  bp.std = Tensor::empty(ctx(), {4, 3}, DType::f32, "std");
  EXPECT_THROW(ops::level_input(rec, Tensor(), bp), Error);
  const Tensor dy = Tensor::empty(ctx(), {4, 8}, DType::f32, "dy");
  const Tensor dm = Tensor::empty(ctx(), {4, 2}, DType::f32, "dm");
  EXPECT_THROW(ops::level_input_backward(rec, dy, {}, {dm}, {dm}), Error);  // 8 columns need Cp = 2
  EXPECT_THROW(
      ops::level_input_backward(rec, dy, {Tensor::empty(ctx(), {3, 2}, DType::f32, "dp")}, {dm}, {dm}),
      Error);
}

TEST(RandomKeep, SeededSortedUniqueSubset) {
  const auto a = nn::random_keep(1000, 300, 42);
  EXPECT_EQ(a, nn::random_keep(1000, 300, 42));  // deterministic
  EXPECT_NE(a, nn::random_keep(1000, 300, 43));  // the seed matters
  ASSERT_EQ(a.size(), 300u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::adjacent_find(a.begin(), a.end()), a.end());
  EXPECT_GE(a.front(), 0);
  EXPECT_LT(a.back(), 1000);
  // Spread over the range, not a prefix: about 30% of each half.
  const auto low = std::count_if(a.begin(), a.end(), [](int32_t i) { return i < 500; });
  EXPECT_GT(low, 110);
  EXPECT_LT(low, 190);
  EXPECT_EQ(nn::random_keep(5, 9, 1), (std::vector<int32_t>{0, 1, 2, 3, 4}));
  EXPECT_TRUE(nn::random_keep(0, 3, 1).empty());
}

}  // namespace
}  // namespace uniplane
