// ops::batch_norm_* where the op harness's declarations (tests/ops/batch_norm.cpp: the training and eval
// forwards with the running statistics and the counter, plain and with the fused activation, and the
// gradients through the op and the tape against central differences) cannot say it: the backward
// accumulating onto a base, the fold into a convolution (host and GPU), bad arguments, and the
// nn::BatchNorm module (names, buffers, torch's running-statistics rule over two steps, eval, optimizers
// leaving the buffers alone).
//
// Tolerances: accumulation 1e-6 + 1e-6 |ref| (one float addition onto the overwritten gradient); module
// forward |y - ref| <= 2e-5 (|y| <= ~4: a few float roundings of normalised values), running statistics
// 1e-6 + 1e-5 |ref|. The GPU fold: |got - ref| <= 1e-6 + 1e-6 |ref| (three float roundings).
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
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::VkTest;

class BatchNorm : public VkTest {};

// x, gamma, beta drawn; the backward overwriting, then accumulating onto random bases: the accumulated
// gradients are the overwritten ones plus the bases. Scalar (C = 3) and vec4 (C = 8) shaders, with and
// without the fused activation.
TEST_F(BatchNorm, BackwardAccumulatesOntoGivenValues) {
  uint32_t seed = 21;
  for (const Shape& shape : {Shape{2, 5, 7, 3}, Shape{3, 9, 11, 8}})
    for (const ops::Activation act : {ops::Activation::none, ops::Activation::relu6}) {
      SCOPED_TRACE(shape_string(shape) + " " + ops::activation_name(act));
      const int64_t c = shape.back();
      const size_t n = size_t(shape_numel(shape));
      const Tensor x = Tensor::from(ctx(), shape, test::mt19937_floats(n, seed++, 1.0f, 5.0f), "x");
      const Tensor dy = Tensor::from(ctx(), shape, test::mt19937_floats(n, seed++, -1, 1), "dy");
      const Tensor gamma = Tensor::from(ctx(), {c}, test::mt19937_floats(size_t(c), seed++, 2.0f, 3.5f), "g");
      const Tensor beta = Tensor::from(ctx(), {c}, test::mt19937_floats(size_t(c), seed++, 0.5f, 2.5f), "b");
      const std::vector<std::vector<float>> base{test::mt19937_floats(n, seed++, -1, 1),
                                                 test::mt19937_floats(size_t(c), seed++, -1, 1),
                                                 test::mt19937_floats(size_t(c), seed++, -1, 1)};
      std::vector<std::vector<float>> got[2];
      for (const bool accumulate : {false, true}) {
        const std::vector<Tensor> d{Tensor::from(ctx(), shape, base[0], "dx"),
                                    Tensor::from(ctx(), {c}, base[1], "dg"),
                                    Tensor::from(ctx(), {c}, base[2], "db")};
        const Tensor y = Tensor::empty(ctx(), shape, DType::f32, "y");
        const Tensor stats = Tensor::empty(ctx(), {2 * c}, DType::f32, "stats");
        vk::Recorder rec(ctx());
        ops::batch_norm_forward_train(rec, x, gamma, beta, Tensor(), Tensor(), {1e-5f, 0.1f, act}, y, stats);
        ops::batch_norm_backward(rec, x, gamma, beta, stats, dy, act,
                                 {{d[0], accumulate}, {d[1], accumulate}, {d[2], accumulate}});
        rec.submit_and_wait();
        for (const Tensor& t : d) got[accumulate].push_back(t.download<float>());
      }
      for (size_t k = 0; k < 3; ++k)
        EXPECT_TRUE(ref::accumulated_onto(got[1][k], got[0][k], base[k])) << "gradient " << k;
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
