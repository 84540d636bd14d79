// ops::batch_norm_* against the double references (tests/reference/batch_norm.h) on fixed seeds and odd
// sizes (row counts below, at and across the 64-row chunks; inputs offset by 3 and scaled by 2 so a
// one-pass E[x^2] - E[x]^2 variance would lose digits), the running-statistics update, inference, the
// backward (overwrite and accumulate) and central finite differences of the double forward, the fold
// into a convolution (host and GPU), nn::batch_norm's tape gradients, and the nn::BatchNorm module (names,
// buffers, torch's running-statistics rule over two steps, eval, optimizers leaving the buffers alone).
//
// Tolerances: forward |y - ref| <= 2e-5 (|y| <= ~4: a few float roundings of normalised values);
// running stats and stats rtol 1e-5; backward vs the analytic reference |g - ref| <= 1e-5 max|ref| +
// 1e-4 |ref| (sums over up to 600 rows in float); the analytic reference vs central differences of the
// double forward (h = 1e-5) agree to 1e-6 relative, so comparing the GPU to the differences uses the
// backward tolerance. The GPU fold: |got - ref| <= 1e-6 + 1e-6 |ref| (three float roundings).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "engine/nn/functional_batch_norm.h"
#include "engine/nn/functional_losses.h"
#include "engine/nn/module.h"
#include "engine/nn/optimizer.h"
#include "engine/ops/batch_norm.h"
#include "engine/tensor.h"
#include "engine/vk/recorder.h"
#include "tests/reference/batch_norm.h"
#include "tests/reference/compare.h"
#include "tests/reference/conv2d.h"
#include "tests/support/batch_norm_checks.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::VkTest;

class BatchNorm : public VkTest {};

struct Case {
  Shape shape;  // the last dimension is C
  int64_t m() const { return shape_numel(shape) / shape.back(); }
  int64_t c() const { return shape.back(); }
};

// C % 4 == 0 takes the vec4 shaders, other C the scalar ones; 297 and 600 rows cross several chunks.
const Case kCases[] = {{{2, 5, 7, 3}}, {{1, 256, 5}},   {{3, 9, 11, 13}}, {{1, 1, 600, 1}},
                       {{1, 1}},       {{3, 9, 11, 8}}, {{1, 2, 300, 4}}, {{1, 3, 12}}};

TEST_F(BatchNorm, TrainForwardStatsAndRunningUpdateMatchReference) {
  const float eps = 1e-5f, momentum = 0.3f;
  for (const Case& k : kCases) {
    SCOPED_TRACE(shape_string(k.shape));
    const auto xv =
        test::mt19937_floats(size_t(shape_numel(k.shape)), 1, 1.0f, 5.0f);  // mean 3, half-range 2
    const auto gv = test::mt19937_floats(size_t(k.c()), 2, 0.5f, 1.5f),
               bv = test::mt19937_floats(size_t(k.c()), 3, -1, 1);
    const auto rmv = test::mt19937_floats(size_t(k.c()), 4, -1, 1),
               rvv = test::mt19937_floats(size_t(k.c()), 5, 0.5f, 2);
    const Tensor x = Tensor::from(ctx(), k.shape, xv, "x");
    const Tensor gamma = Tensor::from(ctx(), {k.c()}, gv, "gamma"),
                 beta = Tensor::from(ctx(), {k.c()}, bv, "beta");
    const Tensor rm = Tensor::from(ctx(), {k.c()}, rmv, "rm"), rv = Tensor::from(ctx(), {k.c()}, rvv, "rv");
    const Tensor y = Tensor::empty(ctx(), k.shape, DType::f32, "y");
    const Tensor stats = Tensor::empty(ctx(), {2 * k.c()}, DType::f32, "stats");
    vk::Recorder rec(ctx());
    ops::batch_norm_forward_train(rec, x, gamma, beta, rm, rv, {eps, momentum}, y, stats);
    rec.submit_and_wait();
    const auto want =
        ref::batch_norm_train(test::widen(xv), k.m(), k.c(), test::widen(gv), test::widen(bv), eps);
    EXPECT_TRUE(ref::all_close(y.download<float>(), want.y, 2e-5, 0));
    std::vector<double> want_stats = want.mean, want_rm(size_t(k.c())), want_rv(size_t(k.c()));
    for (size_t j = 0; j < size_t(k.c()); ++j) {
      want_stats.push_back(1.0 / std::sqrt(want.var[j] + eps));
      const double unbiased = k.m() > 1 ? want.var[j] * double(k.m()) / double(k.m() - 1) : want.var[j];
      want_rm[j] = (1 - momentum) * rmv[j] + momentum * want.mean[j];
      want_rv[j] = (1 - momentum) * rvv[j] + momentum * unbiased;
    }
    // rstd of a 1-row batch is 1 / sqrt(eps): the same relative bound holds.
    EXPECT_TRUE(ref::all_close(stats.download<float>(), want_stats, 1e-6, 1e-5));
    EXPECT_TRUE(ref::all_close(rm.download<float>(), want_rm, 1e-6, 1e-5));
    EXPECT_TRUE(ref::all_close(rv.download<float>(), want_rv, 1e-6, 1e-5));
  }
}

TEST_F(BatchNorm, EvalUsesRunningStatistics) {
  const Case k{{2, 3, 5, 7}};
  const auto xv = test::mt19937_floats(size_t(shape_numel(k.shape)), 11, -3, 3);
  const auto gv = test::mt19937_floats(7, 12, 0.5f, 1.5f), bv = test::mt19937_floats(7, 13, -1, 1);
  const auto rmv = test::mt19937_floats(7, 14, -1, 1), rvv = test::mt19937_floats(7, 15, 0.5f, 2);
  const Tensor x = Tensor::from(ctx(), k.shape, xv, "x");
  const Tensor y = Tensor::empty(ctx(), k.shape, DType::f32, "y");
  vk::Recorder rec(ctx());
  ops::batch_norm_forward_eval(rec, x, Tensor::from(ctx(), {7}, gv, "g"), Tensor::from(ctx(), {7}, bv, "b"),
                               Tensor::from(ctx(), {7}, rmv, "rm"), Tensor::from(ctx(), {7}, rvv, "rv"), {},
                               y);
  rec.submit_and_wait();
  const auto want = ref::batch_norm_eval(test::widen(xv), k.m(), 7, test::widen(gv), test::widen(bv),
                                         test::widen(rmv), test::widen(rvv), 1e-5);
  EXPECT_TRUE(ref::all_close(y.download<float>(), want, 2e-5, 1e-6));
}

TEST_F(BatchNorm, BackwardMatchesReferenceAndCentralDifferences) {
  const double eps = 1e-5;
  for (const Case& k : {kCases[0], kCases[2], kCases[3], kCases[5], kCases[6]}) {
    for (const bool accumulate : {false, true}) {
      SCOPED_TRACE(::testing::Message() << shape_string(k.shape) << " accumulate " << accumulate);
      const size_t n = size_t(shape_numel(k.shape)), c = size_t(k.c());
      const auto xv = test::mt19937_floats(n, 21, 1.0f, 5.0f), dyv = test::mt19937_floats(n, 22, -1, 1);
      const auto gv = test::mt19937_floats(c, 23, 0.5f, 1.5f), bv = test::mt19937_floats(c, 24, -1, 1);
      const auto base = test::mt19937_floats(n, 25, -1, 1), base_c = test::mt19937_floats(c, 26, -1, 1);
      const Tensor x = Tensor::from(ctx(), k.shape, xv, "x"), dy = Tensor::from(ctx(), k.shape, dyv, "dy");
      const Tensor gamma = Tensor::from(ctx(), {k.c()}, gv, "gamma"),
                   beta = Tensor::from(ctx(), {k.c()}, bv, "beta");
      const Tensor y = Tensor::empty(ctx(), k.shape, DType::f32, "y");
      const Tensor stats = Tensor::empty(ctx(), {2 * k.c()}, DType::f32, "stats");
      const Tensor dx = Tensor::from(ctx(), k.shape, base, "dx");
      const Tensor dg = Tensor::from(ctx(), {k.c()}, base_c, "dg"),
                   db = Tensor::from(ctx(), {k.c()}, base_c, "db");
      vk::Recorder rec(ctx());
      ops::batch_norm_forward_train(rec, x, gamma, beta, Tensor(), Tensor(), {float(eps), 0.1f}, y, stats);
      ops::batch_norm_backward(rec, x, gamma, beta, stats, dy, ops::Activation::none,
                               {{dx, accumulate}, {dg, accumulate}, {db, accumulate}});
      rec.submit_and_wait();
      const auto got_dx = dx.download<float>();
      auto want = ref::batch_norm_train_backward(test::widen(xv), k.m(), k.c(), test::widen(gv),
                                                 test::widen(dyv), eps);

      // The analytic reference against central differences of the double forward, L = sum(dy * y).
      const auto xd = test::widen(xv), gd = test::widen(gv), bd = test::widen(bv), dyd = test::widen(dyv);
      auto loss = [&](const std::vector<double>& xs, const std::vector<double>& g,
                      const std::vector<double>& b) {
        const auto f = ref::batch_norm_train(xs, k.m(), k.c(), g, b, eps);
        double l = 0;
        for (size_t i = 0; i < n; ++i) l += dyd[i] * f.y[i];
        return l;
      };
      // The shader's dx straight against the differences where it is not accumulated onto a base.
      test::expect_batch_norm_central_differences(loss, xd, gd, bd, want, accumulate ? nullptr : &got_dx,
                                                  n / 9);

      if (accumulate) {
        for (size_t i = 0; i < n; ++i) want.dx[i] += base[i];
        for (size_t j = 0; j < c; ++j) want.dgamma[j] += base_c[j], want.dbeta[j] += base_c[j];
      }
      EXPECT_TRUE(ref::all_close(dx.download<float>(), want.dx, 1e-5 * test::max_abs(want.dx), 1e-4));
      EXPECT_TRUE(ref::all_close(dg.download<float>(), want.dgamma, 1e-5 * test::max_abs(want.dgamma), 1e-4));
      EXPECT_TRUE(ref::all_close(db.download<float>(), want.dbeta, 1e-5 * test::max_abs(want.dbeta), 1e-4));
    }
  }
}

TEST_F(BatchNorm, FoldIntoConvolutionEqualsConvThenEvalNorm) {
  ref::Conv2dShape s;
  s.n = 1, s.h = 5, s.w = 7, s.cin = 3, s.cout = 4, s.k = 3, s.stride = 1, s.pad = 1;
  const auto xv = test::mt19937_floats(size_t(s.n * s.h * s.w * s.cin), 31, -1, 1);
  auto wv = test::mt19937_floats(size_t(s.cout * 9 * s.cin), 32, -1, 1);
  const auto gv = test::mt19937_floats(4, 33, 0.5f, 1.5f), bv = test::mt19937_floats(4, 34, -1, 1);
  const auto mv = test::mt19937_floats(4, 35, -1, 1), vv = test::mt19937_floats(4, 36, 0.5f, 2);
  const auto z = ref::conv2d(s, test::widen(xv), test::widen(wv), {});
  const auto want = ref::batch_norm_eval(z, s.ho() * s.wo(), 4, test::widen(gv), test::widen(bv),
                                         test::widen(mv), test::widen(vv), 1e-5);
  std::vector<float> bias;
  ops::fold_batch_norm(wv, bias, gv, bv, mv, vv, 1e-5f);
  const auto got = ref::conv2d(s, test::widen(xv), test::widen(wv), test::widen(bias));
  EXPECT_TRUE(ref::all_close(std::vector<float>(got.begin(), got.end()), want, 1e-5, 1e-5));
  std::vector<float> bad_var = vv;
  bad_var[2] = -1;
  EXPECT_THROW(ops::fold_batch_norm(wv, bias, gv, bv, mv, bad_var, 1e-5f), Error);
}

TEST_F(BatchNorm, RejectsBadArguments) {
  const Tensor x = Tensor::empty(ctx(), {2, 3, 4}, DType::f32, "x");
  const Tensor c4 = Tensor::empty(ctx(), {4}, DType::f32, "c4"),
               c3 = Tensor::empty(ctx(), {3}, DType::f32, "c3");
  const Tensor s8 = Tensor::empty(ctx(), {8}, DType::f32, "s8");
  const Tensor y = Tensor::empty(ctx(), {2, 3, 4}, DType::f32, "y");
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::batch_norm_forward_train(rec, x, c3, c4, Tensor(), Tensor(), {}, y, s8),
               Error);  // gamma size
  EXPECT_THROW(ops::batch_norm_forward_train(rec, x, c4, c4, Tensor(), Tensor(), {}, y, c4),
               Error);                                                                          // stats size
  EXPECT_THROW(ops::batch_norm_forward_train(rec, x, c4, c4, c4, Tensor(), {}, y, s8), Error);  // one running
  EXPECT_THROW(ops::batch_norm_forward_train(rec, x, c4, c4, Tensor(), Tensor(), {}, x, s8),
               Error);  // y aliases x
  EXPECT_THROW(ops::batch_norm_forward_train(rec, x, c4, c4, Tensor(), Tensor(), {0.0f, 0.1f}, y, s8), Error);
  EXPECT_THROW(ops::batch_norm_backward(rec, x, c4, c4, s8, c4, ops::Activation::none, {}),
               Error);  // dy shape
  EXPECT_THROW(ops::batch_norm_backward(rec, x, c4, c3, s8, x, ops::Activation::none, {}),
               Error);  // beta size
  EXPECT_THROW(ops::batch_norm_forward_train(rec, x, c4, c4, Tensor(), Tensor(), {}, y, s8, c4),
               Error);  // num_batches_tracked is one value
}

// nn::batch_norm on the tape: y = bn(x) (training, batch statistics), loss = mse(y, t); d loss / d x,
// gamma, beta against central differences of the double reference (h = 1e-5), backward tolerance.
TEST_F(BatchNorm, TapeGradientsMatchCentralDifferences) {
  const Shape shape{2, 5, 3, 6};
  const int64_t m = 30, c = 6;
  const size_t n = size_t(m * c);
  const auto xv = test::mt19937_floats(n, 41, -2, 4), tv = test::mt19937_floats(n, 42, -1, 1);
  const auto gv = test::mt19937_floats(size_t(c), 43, 0.5f, 1.5f),
             bv = test::mt19937_floats(size_t(c), 44, -1, 1);
  nn::Tape tape(ctx());
  const Tensor x = Tensor::from(ctx(), shape, xv, "x");
  nn::Parameter gamma, beta;
  gamma.name = "bn.weight";
  gamma.value = Tensor::from(ctx(), {c}, gv, gamma.name);
  beta.name = "bn.bias";
  beta.value = Tensor::from(ctx(), {c}, bv, beta.name);
  tape.track(x);
  tape.track(gamma.value);
  tape.track(beta.value);
  vk::Recorder rec(ctx());
  const Tensor y = nn::batch_norm(rec, &tape, x, gamma, beta, Tensor(), Tensor(), {}, true);
  const Tensor loss = nn::mse_loss(rec, &tape, y, Tensor::from(ctx(), shape, tv, "t"));
  tape.backward(rec, loss);
  rec.submit_and_wait();
  auto ref_loss = [&](const std::vector<double>& xs, const std::vector<double>& g,
                      const std::vector<double>& b) {
    const auto f = ref::batch_norm_train(xs, m, c, g, b, 1e-5);
    double l = 0;
    for (size_t i = 0; i < n; ++i) l += (f.y[i] - tv[i]) * (f.y[i] - tv[i]);
    return l / double(n);
  };
  const std::vector<std::vector<double>> base{test::widen(xv), test::widen(gv), test::widen(bv)};
  const Tensor* leaves[3] = {&x, &gamma.value, &beta.value};
  test::expect_tape_central_differences(tape, leaves, base, ref_loss);
}

// ops::batch_norm_fold against the fold in double, with and without a conv bias, dense and depthwise
// weight shapes (odd sizes).
TEST_F(BatchNorm, GpuFoldMatchesDoubleReference) {
  uint32_t seed = 60;
  for (const Shape& wshape : {Shape{5, 3, 3, 7}, Shape{13, 5, 5, 1}, Shape{1, 1}})
    for (const bool with_bias : {false, true}) {
      SCOPED_TRACE(shape_string(wshape) + (with_bias ? " with bias" : " no bias"));
      const int64_t c = wshape[0], per = shape_numel(wshape) / c;
      const auto wv = test::mt19937_floats(size_t(c * per), seed++, -1, 1),
                 cb = test::mt19937_floats(size_t(c), seed++, -1, 1);
      const auto gv = test::mt19937_floats(size_t(c), seed++, 0.5f, 1.5f),
                 bv = test::mt19937_floats(size_t(c), seed++, -1, 1);
      const auto mv = test::mt19937_floats(size_t(c), seed++, -1, 1),
                 vv = test::mt19937_floats(size_t(c), seed++, 0.01f, 3);
      const Tensor w = Tensor::from(ctx(), wshape, wv, "w"), bias = Tensor::from(ctx(), {c}, cb, "cb");
      const Tensor g = Tensor::from(ctx(), {c}, gv, "g"), b = Tensor::from(ctx(), {c}, bv, "b");
      const Tensor mean = Tensor::from(ctx(), {c}, mv, "mean"), var = Tensor::from(ctx(), {c}, vv, "var");
      const Tensor fw = Tensor::empty(ctx(), wshape, DType::f32, "fw"),
                   fb = Tensor::empty(ctx(), {c}, DType::f32, "fb");
      vk::Recorder rec(ctx());
      ops::batch_norm_fold(rec, w, with_bias ? bias : Tensor(), g, b, mean, var, 1e-5f, fw, fb);
      rec.submit_and_wait();
      std::vector<double> want_w(wv.size()), want_b(static_cast<size_t>(c));
      for (int64_t o = 0; o < c; ++o) {
        const double sc = double(gv[size_t(o)]) / std::sqrt(double(vv[size_t(o)]) + 1e-5);
        for (int64_t i = 0; i < per; ++i) want_w[size_t(o * per + i)] = double(wv[size_t(o * per + i)]) * sc;
        want_b[size_t(o)] = ((with_bias ? double(cb[size_t(o)]) : 0.0) - mv[size_t(o)]) * sc + bv[size_t(o)];
      }
      EXPECT_TRUE(ref::all_close(fw.download<float>(), want_w, 1e-6, 1e-6));
      EXPECT_TRUE(ref::all_close(fb.download<float>(), want_b, 1e-6, 1e-6));
      vk::Recorder bad(ctx());
      EXPECT_THROW(ops::batch_norm_fold(bad, w, Tensor(), g, b, mean, var, 1e-5f, fw, w),
                   Error);  // bias size
      EXPECT_THROW(ops::batch_norm_fold(bad, w, Tensor(), g, b, mean, var, 1e-5f, w, fb),
                   Error);  // aliases w
    }
}

// A root module holding an nn::BatchNorm "bn": torch's names and initial values, two training steps
// following torch's rule (momentum 0.1, unbiased running variance, num_batches_tracked 2), eval with the
// running statistics, the one-row refusal, and optimizer steps (AdamW and SGD, decay and clipping on)
// that leave every buffer untouched.
TEST_F(BatchNorm, ModuleKeepsTorchBuffersAndOptimizersLeaveThemAlone) {
  struct Net : nn::Module {
    nn::BatchNorm* bn = &add_module<nn::BatchNorm>("bn", 5);
  } net;
  net.add_buffer("extra", {3}, 2.5f);
  EXPECT_THROW(net.add_buffer("extra", {1}, 0), Error);
  EXPECT_THROW(net.add_parameter("extra", {1}, nn::Init::zeros()), Error);
  net.materialize(ctx(), 1);
  EXPECT_THROW(net.add_buffer("late", {1}, 0), Error);
  std::vector<std::string> names, buffers;
  for (nn::Parameter* p : net.parameters()) names.push_back(p->name);
  for (nn::Buffer* b : net.buffers()) buffers.push_back(b->name);
  EXPECT_EQ(names, (std::vector<std::string>{"bn.weight", "bn.bias"}));
  EXPECT_EQ(buffers, (std::vector<std::string>{"extra", "bn.running_mean", "bn.running_var",
                                               "bn.num_batches_tracked"}));
  EXPECT_EQ(net.bn->arena().buffer("extra").value.download<float>(), (std::vector<float>{2.5f, 2.5f, 2.5f}));
  EXPECT_EQ(net.bn->weight().value.download<float>(), std::vector<float>(5, 1.0f));
  EXPECT_EQ(net.bn->running_var().value.download<float>(), std::vector<float>(5, 1.0f));
  EXPECT_EQ(net.bn->num_batches_tracked().value.download<float>(), std::vector<float>{0.0f});

  const Shape shape{3, 7, 5};  // 21 rows
  const int64_t m = 21, c = 5;
  const auto gv = test::mt19937_floats(size_t(c), 70, 0.5f, 1.5f),
             bv = test::mt19937_floats(size_t(c), 71, -1, 1);
  net.bn->weight().value.upload(gv);
  net.bn->bias().value.upload(bv);
  std::vector<double> rm(size_t(c), 0.0), rv(size_t(c), 1.0);
  uint64_t version = net.arena().version();
  for (uint32_t step = 0; step < 2; ++step) {
    const auto xv = test::mt19937_floats(size_t(m * c), 72 + step, -2, 4);
    vk::Recorder rec(ctx());
    const Tensor y = net.bn->forward(rec, Tensor::from(ctx(), shape, xv, "x"));
    rec.submit_and_wait();
    EXPECT_GT(net.arena().version(), version);
    version = net.arena().version();
    const auto want = ref::batch_norm_train(test::widen(xv), m, c, test::widen(gv), test::widen(bv), 1e-5);
    EXPECT_TRUE(ref::all_close(y.download<float>(), want.y, 2e-5, 0));
    for (size_t i = 0; i < size_t(c); ++i) {
      rm[i] = 0.9 * rm[i] + 0.1 * want.mean[i];
      rv[i] = 0.9 * rv[i] + 0.1 * want.var[i] * double(m) / double(m - 1);
    }
    EXPECT_TRUE(ref::all_close(net.bn->running_mean().value.download<float>(), rm, 1e-6, 1e-5));
    EXPECT_TRUE(ref::all_close(net.bn->running_var().value.download<float>(), rv, 1e-6, 1e-5));
  }
  EXPECT_EQ(net.bn->num_batches_tracked().value.download<float>(), std::vector<float>{2.0f});

  net.eval();
  const auto xv = test::mt19937_floats(size_t(m * c), 80, -2, 4);
  {
    vk::Recorder rec(ctx());
    const Tensor y = net.bn->forward(rec, Tensor::from(ctx(), shape, xv, "x"));
    rec.submit_and_wait();
    EXPECT_TRUE(ref::all_close(
        y.download<float>(),
        ref::batch_norm_eval(test::widen(xv), m, c, test::widen(gv), test::widen(bv), rm, rv, 1e-5), 2e-5,
        1e-6));
  }
  net.train();
  {
    vk::Recorder rec(ctx());
    EXPECT_THROW(net.bn->forward(rec, Tensor::empty(ctx(), {1, 1, 5}, DType::f32, "one")), Error);
  }

  // Gradients for gamma and beta through a loss, then steps: parameters move, buffers do not.
  nn::Tape tape(ctx());
  tape.track(net.arena());
  vk::Recorder rec(ctx());
  net.zero_grad(rec);
  const Tensor y = net.bn->forward(rec, Tensor::from(ctx(), shape, xv, "x"), &tape);
  tape.backward(
      rec, nn::mse_loss(rec, &tape, y,
                        Tensor::from(ctx(), shape, test::mt19937_floats(size_t(m * c), 81, -1, 1), "t")));
  rec.submit_and_wait();
  nn::AdamWOptions adam_options;
  adam_options.weight_decay = 0.5;
  adam_options.clip.max_norm = 1e-3;
  nn::AdamW adamw(net.arena(), adam_options);
  nn::SgdOptions sgd_options;
  sgd_options.weight_decay = 0.5;
  sgd_options.clip.max_norm = 1e-3;
  nn::Sgd sgd(net.arena(), sgd_options);
  for (nn::Optimizer* opt : {static_cast<nn::Optimizer*>(&adamw), static_cast<nn::Optimizer*>(&sgd)}) {
    SCOPED_TRACE(opt->kind());
    const auto buffers_before = net.arena().buffer_values().download<float>();
    const auto values_before = net.arena().values().download<float>();
    vk::Recorder step(ctx());
    opt->step(step, 0.1);
    step.submit_and_wait();
    EXPECT_GT(net.arena().version(), version);
    version = net.arena().version();
    EXPECT_EQ(net.arena().buffer_values().download<float>(), buffers_before);
    EXPECT_NE(net.arena().values().download<float>(), values_before);
  }
}

}  // namespace
}  // namespace uniplane
