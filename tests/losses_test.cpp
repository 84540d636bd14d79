// The loss shaders' edge cases (shaders/loss/): every backward overwrites every element of its target
// or adds onto it; a zero row of the cosine distance; forwards over several pass-1 chunks against the
// double references (tests/reference/losses.h); the weighted sum of two losses; bad inputs. Each loss's
// value and its gradient against central differences on odd sizes are op-harness cases
// (tests/ops/losses.cpp).
//
// Tolerances: an accumulated gradient is the overwritten one plus the start to 1e-6 (one rounding of
// values below 2); the chunked forwards to 3e-5 relative (f32 sums of ~4e4 terms).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "engine/nn/rng.h"
#include "engine/ops/basic.h"
#include "engine/ops/losses.h"
#include "tests/reference/compare.h"
#include "tests/reference/losses.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::random_floats;
using test::widen;

class Losses : public test::VkTest {
 protected:
  float loss_of(const Tensor& stats) { return ops::loss_value(stats).download<float>()[0]; }
};

using Backward = std::function<void(vk::Recorder&, const Tensor& dloss, const ops::GradOut& dx)>;

// Each backward writes every element when overwriting (the target starts as NaN) and adds exactly its
// gradient when accumulating onto a known start.
TEST_F(Losses, BackwardsOverwriteOrAccumulate) {
  nn::Rng rng(707);
  const Shape shape{7, 13};
  const Tensor x = Tensor::from(ctx(), shape, random_floats(rng, 91, -2, 2), "x");
  const Tensor t = Tensor::from(ctx(), shape, random_floats(rng, 91, 0, 1), "t");
  std::vector<int32_t> yv(7);
  for (int32_t& y : yv) y = int32_t(rng.below(13));
  const Tensor y = Tensor::from(ctx(), {7}, yv, "y");
  const Tensor dloss = Tensor::from(ctx(), {1}, std::vector<float>{0.7f}, "dloss");
  Tensor ce_stats, dice_stats;
  {
    vk::Recorder rec(ctx());
    ce_stats = ops::softmax_cross_entropy_forward(rec, x, y);
    dice_stats = ops::dice_forward(rec, x, t, {true, 1.0f});
    rec.submit_and_wait();
  }
  const std::vector<std::pair<std::string, Backward>> backwards = {
      {"mse",
       [&](vk::Recorder& r, const Tensor& dl, const ops::GradOut& g) { ops::mse_backward(r, x, t, dl, g); }},
      {"bce_with_logits",
       [&](vk::Recorder& r, const Tensor& dl, const ops::GradOut& g) {
         ops::bce_with_logits_backward(r, x, t, {2.0f}, dl, g);
       }},
      {"softmax_cross_entropy",
       [&](vk::Recorder& r, const Tensor& dl, const ops::GradOut& g) {
         ops::softmax_cross_entropy_backward(r, x, y, {}, ce_stats, dl, g);
       }},
      {"dice",
       [&](vk::Recorder& r, const Tensor& dl, const ops::GradOut& g) {
         ops::dice_backward(r, x, t, {true, 1.0f}, dice_stats, dl, g);
       }},
      {"cosine_distance", [&](vk::Recorder& r, const Tensor& dl, const ops::GradOut& g) {
         ops::cosine_distance_backward(r, x, t, {}, dl, g);
       }}};
  for (const auto& [name, backward] : backwards) {
    SCOPED_TRACE(name);
    Tensor dx = Tensor::empty(ctx(), shape, DType::f32, "dx");
    {
      vk::Recorder rec(ctx());
      ops::fill(rec, dx, std::nanf(""));
      backward(rec, dloss, {dx, false});
      rec.submit_and_wait();
    }
    std::vector<double> want = widen(dx.download<float>());
    for (double& g : want) g += 0.25;
    dx.upload(std::vector<float>(91, 0.25f));
    {
      vk::Recorder rec(ctx());
      backward(rec, dloss, {dx, true});
      rec.submit_and_wait();
    }
    EXPECT_TRUE(ref::all_close(dx.download<float>(), want, 1e-6, 0));
  }
}

// A zero row is defined (its norm clamped to eps: cosine 0, loss 1, gradient t / (eps |t|) · s = 0 for
// the absolute form, whose sign at c = 0 is 0).
TEST_F(Losses, CosineDistanceOfAZeroRow) {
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
