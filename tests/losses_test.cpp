// Loss shaders (shaders/loss/) against the double references in tests/reference/losses.cpp: the forward
// on random inputs (fixed seeds, odd sizes), the backward against central finite differences of the
// reference (h = 1e-6 in double, so the differences are exact to ~1e-9), with an upstream gradient of
// 0.7 to check that it scales, and the accumulate path.
//
// Tolerances: forward within 1e-5 relative (f32 sums of a few thousand terms); gradients within
// 1e-6 * max|g| + 1e-4 |g| per element (f32 arithmetic on values of order one).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "engine/nn/rng.h"
#include "engine/ops/basic.h"
#include "engine/ops/losses.h"
#include "tests/reference/compare.h"
#include "tests/reference/losses.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

constexpr double kUpstream = 0.7;

using test::max_abs;
using test::random_floats;
using test::widen;

class Losses : public test::VkTest {
 protected:
  // Runs backward twice (overwrite, then accumulate onto a known start) and checks both against `want`.
  void check_backward(
      const Tensor& x, const std::vector<double>& want,
      const std::function<void(vk::Recorder&, const Tensor&, const ops::GradOut&)>& backward) {
    const Tensor dloss = Tensor::from(ctx(), {1}, std::vector<float>{float(kUpstream)}, "dloss");
    std::vector<double> scaled = want;
    for (double& g : scaled) g *= kUpstream;
    const double atol = 1e-6 * max_abs(scaled);
    ASSERT_GT(max_abs(scaled), 0.0) << "a gradient check on an all-zero gradient cannot fail";
    Tensor dx = Tensor::empty(ctx(), x.shape(), DType::f32, "dx");
    {
      vk::Recorder rec(ctx());
      ops::fill(rec, dx, std::nanf(""));  // every element must be written
      backward(rec, dloss, {dx, false});
      rec.submit_and_wait();
    }
    EXPECT_TRUE(ref::all_close(dx.download<float>(), scaled, atol, 1e-4)) << "overwrite";
    const std::vector<float> start(size_t(x.numel()), 0.25f);
    dx.upload(start);
    {
      vk::Recorder rec(ctx());
      backward(rec, dloss, {dx, true});
      rec.submit_and_wait();
    }
    std::vector<double> acc = scaled;
    for (double& g : acc) g += 0.25;
    EXPECT_TRUE(ref::all_close(dx.download<float>(), acc, atol, 1e-4)) << "accumulate";
  }

  float loss_of(const Tensor& stats) { return ops::loss_value(stats).download<float>()[0]; }
};

TEST_F(Losses, MseForwardAndBackward) {
  nn::Rng rng(101);
  const Shape shape{13, 29};
  const auto xv = random_floats(rng, 13 * 29, -2, 2), tv = random_floats(rng, 13 * 29, -1, 1);
  const Tensor x = Tensor::from(ctx(), shape, xv, "x"), t = Tensor::from(ctx(), shape, tv, "t");
  const auto xd = widen(xv), td = widen(tv);
  vk::Recorder rec(ctx());
  const Tensor stats = ops::mse_forward(rec, x, t);
  rec.submit_and_wait();
  const double want = ref::mse(xd, td);
  EXPECT_NEAR(loss_of(stats), want, 1e-5 * want);
  const auto g =
      ref::central_difference(xd, 1e-6, [&](const std::vector<double>& v) { return ref::mse(v, td); });
  check_backward(x, g, [&](vk::Recorder& r, const Tensor& dl, const ops::GradOut& dx) {
    ops::mse_backward(r, x, t, dl, dx);
  });
}

TEST_F(Losses, BceWithLogitsStableAndWeighted) {
  nn::Rng rng(202);
  const int64_t n = 1001;
  auto xv = random_floats(rng, size_t(n), -6, 6);
  // Large logits where a naive log(sigmoid) overflows or loses everything.
  xv[0] = 30, xv[1] = -30, xv[2] = 80, xv[3] = -80;
  auto tv = random_floats(rng, size_t(n), 0, 1);
  tv[0] = 0, tv[1] = 1, tv[2] = 0, tv[3] = 1;                           // the large losses
  for (size_t i = 4; i < 300; ++i) tv[i] = tv[i] < 0.5f ? 0.0f : 1.0f;  // hard labels too
  const Tensor x = Tensor::from(ctx(), {n}, xv, "logits"), t = Tensor::from(ctx(), {n}, tv, "t");
  const auto xd = widen(xv), td = widen(tv);
  for (float pw : {1.0f, 3.5f}) {
    SCOPED_TRACE("pos_weight " + std::to_string(pw));
    const ops::BceOptions o{pw};
    vk::Recorder rec(ctx());
    const Tensor stats = ops::bce_with_logits_forward(rec, x, t, o);
    rec.submit_and_wait();
    const double want = ref::bce_with_logits(xd, td, pw);
    EXPECT_GT(want, 80.0 / double(n));  // the x = -80, t = 1 term alone
    EXPECT_NEAR(loss_of(stats), want, 1e-5 * want);
    const auto g = ref::central_difference(
        xd, 1e-6, [&](const std::vector<double>& v) { return ref::bce_with_logits(v, td, pw); });
    check_backward(x, g, [&](vk::Recorder& r, const Tensor& dl, const ops::GradOut& dx) {
      ops::bce_with_logits_backward(r, x, t, o, dl, dx);
    });
  }
}

TEST_F(Losses, SoftmaxCrossEntropyWithClassWeights) {
  nn::Rng rng(303);
  const int64_t rows = 301, classes = 11;  // > 256 rows: invocations take several
  const auto xv = random_floats(rng, size_t(rows * classes), -4, 4);
  std::vector<int32_t> yv(static_cast<size_t>(rows));
  for (int32_t& y : yv) y = int32_t(rng.below(uint64_t(classes)));
  yv[5] = -1, yv[9] = int32_t(classes), yv[270] = -7;  // ignored
  const auto wv = random_floats(rng, size_t(classes), 0.2, 2.0);
  const Tensor x = Tensor::from(ctx(), {rows, classes}, xv, "logits");
  const Tensor y = Tensor::from(ctx(), {rows}, yv, "y");
  const Tensor w = Tensor::from(ctx(), {classes}, wv, "w");
  const auto xd = widen(xv), wd = widen(wv);
  for (bool weighted : {false, true}) {
    SCOPED_TRACE(weighted ? "weighted" : "unweighted");
    const Tensor wt = weighted ? w : Tensor();
    const std::vector<double> wr = weighted ? wd : std::vector<double>{};
    vk::Recorder rec(ctx());
    const Tensor stats = ops::softmax_cross_entropy_forward(rec, x, y, wt);
    rec.submit_and_wait();
    const double want = ref::softmax_cross_entropy(xd, yv, classes, wr);
    EXPECT_NEAR(loss_of(stats), want, 1e-5 * want);
    const auto g = ref::central_difference(xd, 1e-6, [&](const std::vector<double>& v) {
      return ref::softmax_cross_entropy(v, yv, classes, wr);
    });
    // Rows 5 and 9 are ignored: their gradient is zero.
    for (int64_t c = 0; c < classes; ++c) ASSERT_EQ(g[size_t(5 * classes + c)], 0.0);
    check_backward(x, g, [&](vk::Recorder& r, const Tensor& dl, const ops::GradOut& dx) {
      ops::softmax_cross_entropy_backward(r, x, y, wt, stats, dl, dx);
    });
  }
}

TEST_F(Losses, DiceOnSoftMasks) {
  nn::Rng rng(404);
  const int64_t rows = 5, n = 301;
  const auto tv = random_floats(rng, size_t(rows * n), 0, 1);
  for (bool logits : {true, false}) {
    SCOPED_TRACE(logits ? "logits" : "probabilities");
    const auto xv =
        logits ? random_floats(rng, size_t(rows * n), -3, 3) : random_floats(rng, size_t(rows * n), 0, 1);
    const Tensor x = Tensor::from(ctx(), {rows, n}, xv, "x"), t = Tensor::from(ctx(), {rows, n}, tv, "t");
    const auto xd = widen(xv), td = widen(tv);
    const ops::DiceOptions o{logits, 1.0f};
    vk::Recorder rec(ctx());
    const Tensor stats = ops::dice_forward(rec, x, t, o);
    rec.submit_and_wait();
    const double want = ref::dice(xd, td, rows, logits, 1.0);
    EXPECT_NEAR(loss_of(stats), want, 1e-5 * want);
    const auto g = ref::central_difference(
        xd, 1e-6, [&](const std::vector<double>& v) { return ref::dice(v, td, rows, logits, 1.0); });
    check_backward(x, g, [&](vk::Recorder& r, const Tensor& dl, const ops::GradOut& dx) {
      ops::dice_backward(r, x, t, o, stats, dl, dx);
    });
  }
}

// Cosine distance of row vectors, absolute (normals of free sign) and signed, on 1037 rows x 3 (two
// pass-1 chunks of 1024 rows) and 7 rows x 5; the backward against central differences of the reference.
// A zero row is defined (its norm clamped to eps: cosine 0, loss 1, gradient t / (eps |t|) · s = 0 for
// the absolute form, whose sign at c = 0 is 0).
TEST_F(Losses, CosineDistanceOfRows) {
  nn::Rng rng(606);
  for (const auto& [rows, cols] : {std::pair<int64_t, int64_t>{1037, 3}, {7, 5}})
    for (bool absolute : {true, false}) {
      SCOPED_TRACE(std::to_string(rows) + "x" + std::to_string(cols) + (absolute ? " absolute" : " signed"));
      const auto xv = random_floats(rng, size_t(rows * cols), -2, 2);
      const auto tv = random_floats(rng, size_t(rows * cols), -1, 1);
      const Tensor x = Tensor::from(ctx(), {rows, cols}, xv, "x"),
                   t = Tensor::from(ctx(), {rows, cols}, tv, "t");
      const auto xd = widen(xv), td = widen(tv);
      const ops::CosineOptions o{absolute, 1e-6f};
      vk::Recorder rec(ctx());
      const Tensor stats = ops::cosine_distance_forward(rec, x, t, o);
      rec.submit_and_wait();
      const double want = ref::cosine_distance(xd, td, rows, absolute, 1e-6);
      EXPECT_NEAR(loss_of(stats), want, 1e-5 * want);
      const auto g = ref::central_difference(xd, 1e-6, [&](const std::vector<double>& v) {
        return ref::cosine_distance(v, td, rows, absolute, 1e-6);
      });
      check_backward(x, g, [&](vk::Recorder& r, const Tensor& dl, const ops::GradOut& dx) {
        ops::cosine_distance_backward(r, x, t, o, dl, dx);
      });
    }
  // A zero row: loss 1 for that row, a finite gradient.
  const Tensor x = Tensor::from(ctx(), {2, 3}, std::vector<float>{0, 0, 0, 1, 0, 0}, "x");
  const Tensor t = Tensor::from(ctx(), {2, 3}, std::vector<float>{0, 0, 1, 2, 0, 0}, "t");
  const Tensor dloss = Tensor::from(ctx(), {1}, std::vector<float>{1.0f}, "dloss");
  Tensor dx = Tensor::empty(ctx(), {2, 3}, DType::f32, "dx");
  vk::Recorder rec(ctx());
  const Tensor stats = ops::cosine_distance_forward(rec, x, t, {});
  ops::cosine_distance_backward(rec, x, t, {}, dloss, {dx, false});
  rec.submit_and_wait();
  EXPECT_NEAR(loss_of(stats), 0.5, 1e-6);  // (1 + 0) / 2
  for (float v : dx.download<float>()) EXPECT_EQ(v, 0.0f);
}

// Inputs over several pass-1 chunks (16384 elements, 1024 rows): the forwards against the references,
// and dice's per-row sums (what its backward reads). f32 sums of ~4e4 terms: within 3e-5 relative.
TEST_F(Losses, ForwardsOverSeveralChunks) {
  nn::Rng rng(505);
  const int64_t n = 2 * 16384 + 7235;
  const auto xv = random_floats(rng, size_t(n), -3, 3), tv = random_floats(rng, size_t(n), 0, 1);
  const auto xd = widen(xv), td = widen(tv);
  const Tensor x = Tensor::from(ctx(), {n}, xv, "x"), t = Tensor::from(ctx(), {n}, tv, "t");
  const int64_t rows = 2 * 1024 + 301, classes = 3;
  const auto lv = random_floats(rng, size_t(rows * classes), -3, 3);
  std::vector<int32_t> yv(static_cast<size_t>(rows));
  for (int32_t& y : yv) y = int32_t(rng.below(uint64_t(classes)));
  const Tensor logits = Tensor::from(ctx(), {rows, classes}, lv, "logits"),
               y = Tensor::from(ctx(), {rows}, yv, "y");
  const int64_t masks = 2, per_mask = n / masks;  // 20001 values: two chunks per mask
  const Tensor xm = x.slice(0, masks * per_mask).reshape({masks, per_mask});
  const Tensor tm = t.slice(0, masks * per_mask).reshape({masks, per_mask});
  vk::Recorder rec(ctx());
  const Tensor mse = ops::mse_forward(rec, x, t);
  const Tensor bce = ops::bce_with_logits_forward(rec, x, t, {2.0f});
  const Tensor ce = ops::softmax_cross_entropy_forward(rec, logits, y);
  const Tensor dice = ops::dice_forward(rec, xm, tm, {true, 1.0f});
  rec.submit_and_wait();
  const double want_mse = ref::mse(xd, td), want_bce = ref::bce_with_logits(xd, td, 2.0);
  const double want_ce = ref::softmax_cross_entropy(widen(lv), yv, classes, {});
  const std::vector<double> xmd(xd.begin(), xd.begin() + masks * per_mask),
      tmd(td.begin(), td.begin() + masks * per_mask);
  const double want_dice = ref::dice(xmd, tmd, masks, true, 1.0);
  EXPECT_NEAR(loss_of(mse), want_mse, 3e-5 * want_mse);
  EXPECT_NEAR(loss_of(bce), want_bce, 3e-5 * want_bce);
  EXPECT_NEAR(loss_of(ce), want_ce, 3e-5 * want_ce);
  EXPECT_NEAR(ce.download<float>()[1], double(rows), 0.0);  // the weight sum W: every row counts once
  const std::vector<float> st = dice.download<float>();
  EXPECT_NEAR(st[0], want_dice, 3e-5 * want_dice);
  for (int64_t m = 0; m < masks; ++m) {
    double inter = 0, sum = 0;
    for (int64_t j = 0; j < per_mask; ++j) {
      const double q = 1 / (1 + std::exp(-xd[size_t(m * per_mask + j)])), tj = td[size_t(m * per_mask + j)];
      inter += q * tj;
      sum += q + tj;
    }
    EXPECT_NEAR(st[size_t(4 + 2 * m)], inter, 3e-5 * inter) << "mask " << m;
    EXPECT_NEAR(st[size_t(5 + 2 * m)], sum, 3e-5 * sum) << "mask " << m;
  }
}

TEST_F(Losses, WeightedSumOfTwoLosses) {
  const Tensor a = Tensor::from(ctx(), {1}, std::vector<float>{1.5f}, "a");
  const Tensor b = Tensor::from(ctx(), {1}, std::vector<float>{-2.0f}, "b");
  const Tensor dy = Tensor::from(ctx(), {1}, std::vector<float>{0.7f}, "dy");
  const Tensor da = Tensor::from(ctx(), {1}, std::vector<float>{10.0f}, "da");
  const Tensor db = Tensor::from(ctx(), {1}, std::vector<float>{10.0f}, "db");
  vk::Recorder rec(ctx());
  const Tensor y = ops::weighted_sum_forward(rec, a, 0.3f, b, 2.0f);
  ops::weighted_sum_backward(rec, dy, 0.3f, {da, true}, 2.0f, {db, false});
  rec.submit_and_wait();
  EXPECT_NEAR(y.download<float>()[0], 0.3 * 1.5 + 2.0 * -2.0, 1e-6);
  EXPECT_NEAR(da.download<float>()[0], 10.0 + 0.3 * 0.7, 1e-6);  // accumulated
  EXPECT_NEAR(db.download<float>()[0], 2.0 * 0.7, 1e-6);         // overwritten
  vk::Recorder rec2(ctx());
  ops::weighted_sum_backward(rec2, dy, 0.3f, {}, 2.0f, {db, true});  // only b wanted
  EXPECT_THROW(ops::weighted_sum_backward(rec2, dy, 0.3f, {da, false}, 2.0f, {da, false}), Error);
  rec2.submit_and_wait();
  EXPECT_NEAR(db.download<float>()[0], 4.0 * 0.7, 1e-6);
}

TEST_F(Losses, BadInputsAreRejected) {
  const Tensor a = Tensor::from(ctx(), {3, 4}, std::vector<float>(12, 0.5f), "a");
  const Tensor b = Tensor::from(ctx(), {4, 3}, std::vector<float>(12, 0.5f), "b");
  const Tensor y = Tensor::from(ctx(), {2}, std::vector<int32_t>{0, 1}, "y");
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::mse_forward(rec, a, b), Error);
  EXPECT_THROW(ops::softmax_cross_entropy_forward(rec, a, y), Error);  // 2 targets for 3 rows
  EXPECT_THROW(ops::bce_with_logits_forward(rec, a, a, ops::BceOptions{0.0f}), Error);
  EXPECT_THROW(ops::dice_forward(rec, a, a, ops::DiceOptions{true, 0.0f}), Error);
  EXPECT_THROW(ops::cosine_distance_forward(rec, a, b), Error);  // shapes differ
  EXPECT_THROW(ops::cosine_distance_forward(rec, a.reshape({12}), a.reshape({12})),
               Error);  // not rows x cols
  EXPECT_THROW(ops::cosine_distance_forward(rec, a, a, ops::CosineOptions{true, 0.0f}), Error);
}

}  // namespace
}  // namespace uniplane
