// The batch norm's fused activation (ops::BatchNormParams::activation: y = act(bn(x)) in one pass, the
// backward masking dy by act' at the recomputed input) and the num_batches_tracked increment folded into
// the finalisation, against double references: forward (training and eval), the backward (overwrite and
// accumulate) against the analytic reference of bn's backward applied to dy act'(h) and against central
// differences of the double forward, and nn::batch_norm's tape gradients with the activation.
//
// Shapes: odd C (scalar shaders) and C % 4 == 0 (vec4 shaders), rows across the 64-row chunks. gamma in
// [2, 3.5] and beta in [0.5, 2.5] put h = gamma xhat + beta on both sides of relu's kink and of relu6's
// two; every case takes the first seed whose h populates each region and keeps 1e-4 away from the
// kinks (nearer, the float and double masks, and a difference step of 1e-5, could straddle one).
//
// Tolerances as batch_norm_test: forward |y - ref| <= 2e-5 + 1e-6 |ref|; backward |g - ref| <= 1e-5
// max|ref| + 1e-4 |ref|; the analytic reference vs central differences (h = 1e-5) 1e-6 relative.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "engine/nn/functional_batch_norm.h"
#include "engine/nn/functional_losses.h"
#include "engine/ops/batch_norm.h"
#include "engine/tensor.h"
#include "engine/vk/recorder.h"
#include "tests/reference/batch_norm.h"
#include "tests/reference/compare.h"
#include "tests/support/batch_norm_checks.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using ops::Activation;
using test::VkTest;

class BatchNormFused : public VkTest {};

double act_ref(double h, Activation a) {
  if (a == Activation::relu) return std::max(h, 0.0);
  if (a == Activation::relu6) return std::clamp(h, 0.0, 6.0);
  return h;
}

double act_grad_ref(double h, Activation a) {
  if (a == Activation::relu) return h > 0 ? 1 : 0;
  if (a == Activation::relu6) return h > 0 && h < 6 ? 1 : 0;
  return 1;
}

// Every region of the activation holds values (h < 0, 0 < h < 6, and h > 6 for relu6) and no h lies
// within 1e-4 of a kink.
bool covers_regions_away_from_kinks(const std::vector<double>& h, Activation a) {
  size_t below = 0, inside = 0, above = 0;
  double nearest = 1e9;
  for (double v : h) {
    below += v<0, inside += v> 0 && v<6, above += v> 6;
    nearest = std::min({nearest, std::abs(v), a == Activation::relu6 ? std::abs(v - 6) : 1e9});
  }
  return below > 0 && inside > 0 && (a != Activation::relu6 || above > 0) && nearest > 1e-4;
}

struct Case {
  Shape shape;  // the last dimension is C
  int64_t m() const { return shape_numel(shape) / shape.back(); }
  int64_t c() const { return shape.back(); }
};

const Case kCases[] = {{{2, 5, 7, 3}}, {{1, 3, 100, 8}}, {{3, 9, 11, 13}}, {{1, 1, 261, 4}}};
const Activation kActs[] = {Activation::relu, Activation::relu6};

struct Inputs {
  std::vector<float> x, gamma, beta;
};

// x, gamma, beta from the first seed on from `seed` whose h = bn(x) covers act's regions away from its
// kinks.
Inputs inputs(const Case& k, uint32_t seed, Activation a) {
  for (uint32_t s = seed;; s += 3) {
    Inputs in{test::mt19937_floats(size_t(shape_numel(k.shape)), s, 1.0f, 5.0f),
              test::mt19937_floats(size_t(k.c()), s + 1, 2.0f, 3.5f),
              test::mt19937_floats(size_t(k.c()), s + 2, 0.5f, 2.5f)};
    const auto h = ref::batch_norm_train(test::widen(in.x), k.m(), k.c(), test::widen(in.gamma),
                                         test::widen(in.beta), 1e-5)
                       .y;
    if (covers_regions_away_from_kinks(h, a)) return in;
  }
}

TEST_F(BatchNormFused, ForwardTrainEvalAndCounterMatchReference) {
  const float eps = 1e-5f;
  uint32_t seed = 100;
  for (const Case& k : kCases)
    for (const Activation a : kActs) {
      SCOPED_TRACE(shape_string(k.shape) + " " + ops::activation_name(a));
      const Inputs in = inputs(k, seed += 100, a);
      const auto rmv = test::mt19937_floats(size_t(k.c()), seed + 50, -1, 1),
                 rvv = test::mt19937_floats(size_t(k.c()), seed + 51, 0.5f, 2);
      const Tensor x = Tensor::from(ctx(), k.shape, in.x, "x");
      const Tensor gamma = Tensor::from(ctx(), {k.c()}, in.gamma, "gamma"),
                   beta = Tensor::from(ctx(), {k.c()}, in.beta, "beta");
      const Tensor rm = Tensor::from(ctx(), {k.c()}, rmv, "rm"), rv = Tensor::from(ctx(), {k.c()}, rvv, "rv");
      const Tensor count = Tensor::from(ctx(), {}, std::vector<float>{5.0f}, "count");
      const Tensor y = Tensor::empty(ctx(), k.shape, DType::f32, "y"),
                   ye = Tensor::empty(ctx(), k.shape, DType::f32, "ye");
      const Tensor stats = Tensor::empty(ctx(), {2 * k.c()}, DType::f32, "stats");
      ops::BatchNormParams p{eps, 0.1f, a};
      vk::Recorder rec(ctx());
      ops::batch_norm_forward_eval(rec, x, gamma, beta, rm, rv, p, ye);  // before the update
      ops::batch_norm_forward_train(rec, x, gamma, beta, rm, rv, p, y, stats, count);
      rec.submit_and_wait();
      const auto f = ref::batch_norm_train(test::widen(in.x), k.m(), k.c(), test::widen(in.gamma),
                                           test::widen(in.beta), eps);
      ASSERT_TRUE(covers_regions_away_from_kinks(f.y, a));
      std::vector<double> want = f.y;
      for (double& v : want) v = act_ref(v, a);
      EXPECT_TRUE(ref::all_close(y.download<float>(), want, 2e-5, 1e-6));
      auto want_eval = ref::batch_norm_eval(test::widen(in.x), k.m(), k.c(), test::widen(in.gamma),
                                            test::widen(in.beta), test::widen(rmv), test::widen(rvv), eps);
      for (double& v : want_eval) v = act_ref(v, a);
      EXPECT_TRUE(ref::all_close(ye.download<float>(), want_eval, 2e-5, 1e-6));
      EXPECT_EQ(count.download<float>(), std::vector<float>{6.0f});
      std::vector<double> want_rm(size_t(k.c()));
      for (size_t j = 0; j < want_rm.size(); ++j) want_rm[j] = 0.9 * rmv[j] + 0.1 * f.mean[j];
      EXPECT_TRUE(ref::all_close(rm.download<float>(), want_rm, 1e-6, 1e-5));
    }
}

TEST_F(BatchNormFused, BackwardMatchesReferenceAndCentralDifferences) {
  const double eps = 1e-5;
  uint32_t seed = 200;
  for (const Case& k : kCases)
    for (const Activation a : kActs)
      for (const bool accumulate : {false, true}) {
        SCOPED_TRACE(::testing::Message() << shape_string(k.shape) << " " << ops::activation_name(a)
                                          << " accumulate " << accumulate);
        const size_t n = size_t(shape_numel(k.shape)), c = size_t(k.c());
        const Inputs in = inputs(k, seed += 100, a);
        const auto dyv = test::mt19937_floats(n, seed + 50, -1, 1);
        const auto base = test::mt19937_floats(n, seed + 51, -1, 1),
                   base_c = test::mt19937_floats(c, seed + 52, -1, 1);
        const Tensor x = Tensor::from(ctx(), k.shape, in.x, "x"),
                     dy = Tensor::from(ctx(), k.shape, dyv, "dy");
        const Tensor gamma = Tensor::from(ctx(), {k.c()}, in.gamma, "gamma"),
                     beta = Tensor::from(ctx(), {k.c()}, in.beta, "beta");
        const Tensor y = Tensor::empty(ctx(), k.shape, DType::f32, "y");
        const Tensor stats = Tensor::empty(ctx(), {2 * k.c()}, DType::f32, "stats");
        const Tensor dx = Tensor::from(ctx(), k.shape, base, "dx");
        const Tensor dg = Tensor::from(ctx(), {k.c()}, base_c, "dg"),
                     db = Tensor::from(ctx(), {k.c()}, base_c, "db");
        vk::Recorder rec(ctx());
        ops::batch_norm_forward_train(rec, x, gamma, beta, Tensor(), Tensor(), {float(eps), 0.1f, a}, y,
                                      stats);
        ops::batch_norm_backward(rec, x, gamma, beta, stats, dy, a,
                                 {{dx, accumulate}, {dg, accumulate}, {db, accumulate}});
        rec.submit_and_wait();

        const auto xd = test::widen(in.x), gd = test::widen(in.gamma), bd = test::widen(in.beta);
        const auto dyd = test::widen(dyv);
        const auto f = ref::batch_norm_train(xd, k.m(), k.c(), gd, bd, eps);
        ASSERT_TRUE(covers_regions_away_from_kinks(f.y, a));
        std::vector<double> dh(n);
        for (size_t i = 0; i < n; ++i) dh[i] = dyd[i] * act_grad_ref(f.y[i], a);
        auto want = ref::batch_norm_train_backward(xd, k.m(), k.c(), gd, dh, eps);

        // The reference against central differences of the double forward, L = sum(dy * act(bn(x))).
        auto loss = [&](const std::vector<double>& xs, const std::vector<double>& g,
                        const std::vector<double>& b) {
          const auto fw = ref::batch_norm_train(xs, k.m(), k.c(), g, b, eps);
          double l = 0;
          for (size_t i = 0; i < n; ++i) l += dyd[i] * act_ref(fw.y[i], a);
          return l;
        };
        const auto got_dx = dx.download<float>();
        test::expect_batch_norm_central_differences(loss, xd, gd, bd, want, accumulate ? nullptr : &got_dx,
                                                    n / 11);

        if (accumulate) {
          for (size_t i = 0; i < n; ++i) want.dx[i] += base[i];
          for (size_t j = 0; j < c; ++j) want.dgamma[j] += base_c[j], want.dbeta[j] += base_c[j];
        }
        EXPECT_TRUE(ref::all_close(got_dx, want.dx, 1e-5 * test::max_abs(want.dx), 1e-4));
        EXPECT_TRUE(
            ref::all_close(dg.download<float>(), want.dgamma, 1e-5 * test::max_abs(want.dgamma), 1e-4));
        EXPECT_TRUE(ref::all_close(db.download<float>(), want.dbeta, 1e-5 * test::max_abs(want.dbeta), 1e-4));
      }
}

// nn::batch_norm with relu6 on the tape: loss = mse(y, t); d loss / d x, gamma, beta against central
// differences of the double reference (C = 8: the vec4 shaders).
TEST_F(BatchNormFused, TapeGradientsWithActivationMatchCentralDifferences) {
  const Case k{{2, 5, 3, 8}};
  const size_t n = size_t(shape_numel(k.shape));
  const Inputs in = inputs(k, 300, Activation::relu6);
  const auto tv = test::mt19937_floats(n, 305, 0, 6);
  nn::Tape tape(ctx());
  const Tensor x = Tensor::from(ctx(), k.shape, in.x, "x");
  nn::Parameter gamma, beta;
  gamma.name = "bn.weight";
  gamma.value = Tensor::from(ctx(), {k.c()}, in.gamma, gamma.name);
  beta.name = "bn.bias";
  beta.value = Tensor::from(ctx(), {k.c()}, in.beta, beta.name);
  tape.track(x);
  tape.track(gamma.value);
  tape.track(beta.value);
  vk::Recorder rec(ctx());
  const Tensor y =
      nn::batch_norm(rec, &tape, x, gamma, beta, Tensor(), Tensor(), {1e-5f, 0.1f, Activation::relu6}, true);
  const Tensor loss = nn::mse_loss(rec, &tape, y, Tensor::from(ctx(), k.shape, tv, "t"));
  tape.backward(rec, loss);
  rec.submit_and_wait();
  ASSERT_TRUE(
      covers_regions_away_from_kinks(ref::batch_norm_train(test::widen(in.x), k.m(), k.c(),
                                                           test::widen(in.gamma), test::widen(in.beta), 1e-5)
                                         .y,
                                     Activation::relu6));
  auto ref_loss = [&](const std::vector<double>& xs, const std::vector<double>& g,
                      const std::vector<double>& b) {
    const auto f = ref::batch_norm_train(xs, k.m(), k.c(), g, b, 1e-5);
    double l = 0;
    for (size_t i = 0; i < n; ++i) {
      const double d = act_ref(f.y[i], Activation::relu6) - tv[i];
      l += d * d;
    }
    return l / double(n);
  };
  const std::vector<std::vector<double>> base{test::widen(in.x), test::widen(in.gamma), test::widen(in.beta)};
  const Tensor* leaves[3] = {&x, &gamma.value, &beta.value};
  test::expect_tape_central_differences(tape, leaves, base, ref_loss);
}

}  // namespace
}  // namespace uniplane
