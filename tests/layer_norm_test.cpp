// Layer norm (engine/ops/layer_norm.h, engine/nn/functional_layer_norm.h) against the double reference: the
// backward (dx, dresidual, dgamma, dbeta, overwritten and accumulated) for C in {6, 37, 66, 96, 2048} and N
// in {1, 37, 301}, plain and with a residual, against the analytic double backward, tolerance 1e-5 * max|g| +
// 1e-4 |g|, itself checked against central differences (h = 1e-5) of the double forward; partial
// gradients and determinism; x as its own residual through the tape; the module's names and init; bad
// shapes. The forward and the tape wrappers' gradients against central differences are op-harness cases
// (tests/ops/layer_norm.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/nn/functional_elementwise.h"
#include "engine/nn/functional_layer_norm.h"
#include "engine/nn/functional_losses.h"
#include "engine/nn/rng.h"
#include "engine/ops/basic.h"
#include "engine/ops/layer_norm.h"
#include "tests/reference/compare.h"
#include "tests/reference/layer_norm.h"
#include "tests/reference/losses.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::max_abs;
using test::random_floats;
using test::widen;

class LayerNormTest : public test::VkTest {};

struct Case {
  int64_t rows, c;
};
const Case kCases[] = {{1, 6}, {37, 6}, {301, 37}, {37, 66}, {301, 96}, {1, 2048}, {37, 2048}};

// The analytic reference backward against central differences of the double forward (loss = sum dy * y).
TEST_F(LayerNormTest, ReferenceBackwardMatchesFiniteDifferences) {
  nn::Rng rng(7);
  const int64_t rows = 4, c = 7;
  const auto v = widen(random_floats(rng, size_t(rows * c), -2, 2)), g = widen(random_floats(rng, size_t(c))),
             b = widen(random_floats(rng, size_t(c))), dy = widen(random_floats(rng, size_t(rows * c)));
  const auto loss = [&](const std::vector<double>& vv, const std::vector<double>& gg,
                        const std::vector<double>& bb) {
    const auto y = ref::layer_norm(vv, rows, c, gg, bb, 1e-5).y;
    double s = 0;
    for (size_t i = 0; i < y.size(); ++i) s += dy[i] * y[i];
    return s;
  };
  const ref::LayerNormBackwardRef want = ref::layer_norm_backward(v, rows, c, g, dy, 1e-5);
  const auto fdv =
      ref::central_difference(v, 1e-5, [&](const std::vector<double>& p) { return loss(p, g, b); });
  const auto fdg =
      ref::central_difference(g, 1e-5, [&](const std::vector<double>& p) { return loss(v, p, b); });
  const auto fdb =
      ref::central_difference(b, 1e-5, [&](const std::vector<double>& p) { return loss(v, g, p); });
  for (size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(want.dv[i], fdv[i], 1e-7) << i;
  for (size_t j = 0; j < g.size(); ++j) {
    EXPECT_NEAR(want.dgamma[j], fdg[j], 1e-7) << j;
    EXPECT_NEAR(want.dbeta[j], fdb[j], 1e-7) << j;
  }
}

TEST_F(LayerNormTest, BackwardMatchesReference) {
  nn::Rng rng(11);
  for (const Case& k : kCases) {
    for (const bool with_res : {false, true}) {
      for (const bool accumulate : {false, true}) {
        SCOPED_TRACE(std::to_string(k.rows) + "x" + std::to_string(k.c) + (with_res ? " +res" : "") +
                     (accumulate ? " accumulate" : ""));
        const size_t n = size_t(k.rows * k.c);
        const auto xv = random_floats(rng, n, -2, 2), rv = random_floats(rng, n),
                   gv = random_floats(rng, size_t(k.c), 0.5, 1.5), dyv = random_floats(rng, n),
                   base = random_floats(rng, n), pbase = random_floats(rng, size_t(k.c));
        const Tensor x = Tensor::from(ctx(), {k.rows, k.c}, xv), res = Tensor::from(ctx(), {k.rows, k.c}, rv),
                     gamma = Tensor::from(ctx(), {k.c}, gv), dy = Tensor::from(ctx(), {k.rows, k.c}, dyv);
        const Tensor beta = Tensor::from(ctx(), {k.c}, std::vector<float>(size_t(k.c), 0.0f));
        const Tensor y = Tensor::empty(ctx(), {k.rows, k.c});
        // Accumulated targets start from random values; overwritten ones from NaN (all must be written).
        const float nan = std::nanf("");
        const auto start = [&](const std::vector<float>& b) {
          return accumulate ? b : std::vector<float>(b.size(), nan);
        };
        const Tensor dx = Tensor::from(ctx(), {k.rows, k.c}, start(base)),
                     dres = Tensor::from(ctx(), {k.rows, k.c}, start(base)),
                     dg = Tensor::from(ctx(), {k.c}, start(pbase)),
                     db = Tensor::from(ctx(), {k.c}, start(pbase));
        const ops::LayerNormStats st = ops::layer_norm_stats(x);
        const Tensor r = with_res ? res : Tensor();
        vk::Recorder rec(ctx());
        ops::layer_norm_forward(rec, x, gamma, beta, 1e-5f, y, st, r);
        ops::LayerNormGrads grads{{dx, accumulate},
                                  with_res ? ops::GradOut{dres, accumulate} : ops::GradOut{},
                                  {dg, accumulate},
                                  {db, accumulate}};
        ops::layer_norm_backward(rec, x, gamma, st, dy, grads, r);
        rec.submit_and_wait();
        const auto v = with_res ? ref::add(widen(xv), widen(rv)) : widen(xv);
        ref::LayerNormBackwardRef want =
            ref::layer_norm_backward(v, k.rows, k.c, widen(gv), widen(dyv), 1e-5);
        const double sv = max_abs(want.dv), sg = max_abs(want.dgamma), sb = max_abs(want.dbeta);
        if (accumulate) {
          want.dv = ref::add(want.dv, widen(base));
          want.dgamma = ref::add(want.dgamma, widen(pbase));
          want.dbeta = ref::add(want.dbeta, widen(pbase));
        }
        EXPECT_TRUE(ref::all_close(dx.download<float>(), want.dv, 1e-5 * sv, 1e-4));
        if (with_res) {
          EXPECT_TRUE(ref::all_close(dres.download<float>(), want.dv, 1e-5 * sv, 1e-4));
        }
        EXPECT_TRUE(ref::all_close(dg.download<float>(), want.dgamma, 1e-5 * sg, 1e-4));
        EXPECT_TRUE(ref::all_close(db.download<float>(), want.dbeta, 1e-5 * sb, 1e-4));
      }
    }
  }
}

// Only some gradients wanted: dgamma alone, dresidual alone; the parameter sums are bit-identical
// between runs (fixed-order reduction).
TEST_F(LayerNormTest, PartialGradientsAndDeterminism) {
  nn::Rng rng(13);
  const int64_t rows = 301, c = 96;
  const size_t n = size_t(rows * c);
  const auto xv = random_floats(rng, n), rv = random_floats(rng, n), gv = random_floats(rng, size_t(c)),
             dyv = random_floats(rng, n);
  const Tensor x = Tensor::from(ctx(), {rows, c}, xv), res = Tensor::from(ctx(), {rows, c}, rv),
               gamma = Tensor::from(ctx(), {c}, gv), beta = Tensor::from(ctx(), {c}, gv),
               dy = Tensor::from(ctx(), {rows, c}, dyv);
  const Tensor y = Tensor::empty(ctx(), {rows, c}), dres = Tensor::empty(ctx(), {rows, c});
  const Tensor dg1 = Tensor::empty(ctx(), {c}), dg2 = Tensor::empty(ctx(), {c});
  const ops::LayerNormStats st = ops::layer_norm_stats(x);
  vk::Recorder rec(ctx());
  ops::layer_norm_forward(rec, x, gamma, beta, 1e-5f, y, st, res);
  ops::LayerNormGrads a;
  a.dgamma = {dg1, false};
  ops::layer_norm_backward(rec, x, gamma, st, dy, a, res);
  ops::LayerNormGrads b;
  b.dgamma = {dg2, false};
  b.dresidual = {dres, false};
  ops::layer_norm_backward(rec, x, gamma, st, dy, b, res);
  rec.submit_and_wait();
  const ref::LayerNormBackwardRef want =
      ref::layer_norm_backward(ref::add(widen(xv), widen(rv)), rows, c, widen(gv), widen(dyv), 1e-5);
  EXPECT_TRUE(ref::all_close(dg1.download<float>(), want.dgamma, 1e-5 * max_abs(want.dgamma), 1e-4));
  EXPECT_TRUE(ref::all_close(dres.download<float>(), want.dv, 1e-5 * max_abs(want.dv), 1e-4));
  EXPECT_EQ(dg1.download<float>(), dg2.download<float>());
}

// add_layer_norm(x, x) = LayerNorm(2x): x gets both gradients.
TEST_F(LayerNormTest, ResidualSameAsInput) {
  nn::Rng rng(23);
  const int64_t rows = 4, c = 8;
  const auto xv = random_floats(rng, size_t(rows * c)), tv = random_floats(rng, size_t(rows * c));
  const auto ones = std::vector<float>(size_t(c), 1.0f), zeros = std::vector<float>(size_t(c), 0.0f);
  const Tensor x = Tensor::from(ctx(), {rows, c}, xv, "x"), target = Tensor::from(ctx(), {rows, c}, tv),
               gamma = Tensor::from(ctx(), {c}, ones), beta = Tensor::from(ctx(), {c}, zeros);
  nn::Tape tape(ctx());
  tape.track(x);
  vk::Recorder rec(ctx());
  const Tensor loss =
      nn::mse_loss(rec, &tape, nn::add_layer_norm(rec, &tape, x, x, gamma, beta, 1e-5f), target);
  tape.backward(rec, loss);
  rec.submit_and_wait();
  const auto fd = ref::central_difference(widen(xv), 1e-5, [&](const std::vector<double>& v) {
    return ref::mse(ref::layer_norm(ref::add(v, v), rows, c, widen(ones), widen(zeros), 1e-5).y, widen(tv));
  });
  EXPECT_TRUE(ref::all_close(tape.find_grad(x)->download<float>(), fd, 1e-5 * max_abs(fd), 1e-4));
}

TEST_F(LayerNormTest, ModuleHasTorchNamesAndInit) {
  nn::LayerNorm ln(66);
  EXPECT_EQ(ln.eps(), 1e-5f);
  nn::ParameterArena& arena = ln.materialize(ctx(), 1);
  ASSERT_NE(arena.find("weight"), nullptr);
  ASSERT_NE(arena.find("bias"), nullptr);
  EXPECT_EQ(ln.weight().value.download<float>(), std::vector<float>(66, 1.0f));
  EXPECT_EQ(ln.bias().value.download<float>(), std::vector<float>(66, 0.0f));
  nn::Rng rng(29);
  const auto xv = random_floats(rng, 3 * 66);
  const Tensor x = Tensor::from(ctx(), {3, 66}, xv);
  vk::Recorder rec(ctx());
  const Tensor y = ln.forward(rec, x);
  rec.submit_and_wait();
  const auto want =
      ref::layer_norm(widen(xv), 3, 66, std::vector<double>(66, 1.0), std::vector<double>(66, 0.0), 1e-5);
  EXPECT_TRUE(ref::all_close(y.download<float>(), want.y, 2e-5, 2e-5));
  // Any leading dimensions: (2, 3, 66) normalises the same 6 rows as (6, 66).
  nn::Rng rng3(30);
  const auto x3v = random_floats(rng3, 6 * 66);
  const Tensor x3 = Tensor::from(ctx(), {2, 3, 66}, x3v);
  vk::Recorder rec3(ctx());
  const Tensor y3 = ln.forward(rec3, x3);
  rec3.submit_and_wait();
  EXPECT_EQ(y3.shape(), x3.shape());
  const auto want3 =
      ref::layer_norm(widen(x3v), 6, 66, std::vector<double>(66, 1.0), std::vector<double>(66, 0.0), 1e-5);
  EXPECT_TRUE(ref::all_close(y3.download<float>(), want3.y, 2e-5, 2e-5));
  EXPECT_THROW(nn::LayerNorm(0), Error);
  EXPECT_THROW(nn::LayerNorm(4, 0.0f), Error);
}

TEST_F(LayerNormTest, EmptyRowsAndBadShapes) {
  const Tensor x = Tensor::empty(ctx(), {5, 6}), gamma = Tensor::empty(ctx(), {6}),
               beta = Tensor::empty(ctx(), {6});
  const ops::LayerNormStats st = ops::layer_norm_stats(x);
  const Tensor y = Tensor::empty(ctx(), {5, 6});
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::layer_norm_forward(rec, x, Tensor::empty(ctx(), {5}), beta, 1e-5f, y, st), Error);
  EXPECT_THROW(ops::layer_norm_forward(rec, x, gamma, Tensor::empty(ctx(), {7}), 1e-5f, y, st), Error);
  EXPECT_THROW(ops::layer_norm_forward(rec, x, gamma, beta, 0.0f, y, st), Error);
  EXPECT_THROW(ops::layer_norm_forward(rec, x, gamma, beta, 1e-5f, Tensor::empty(ctx(), {6, 5}), st), Error);
  EXPECT_THROW(ops::layer_norm_forward(rec, x, gamma, beta, 1e-5f, y, st, Tensor::empty(ctx(), {5, 5})),
               Error);
  EXPECT_THROW(
      ops::layer_norm_forward(rec, Tensor::empty(ctx(), {5, 6}, DType::i32), gamma, beta, 1e-5f, y, st),
      Error);
  EXPECT_THROW(ops::layer_norm_forward(rec, x, gamma, beta, 1e-5f, y, {st.mean, Tensor::empty(ctx(), {4})}),
               Error);
  ops::LayerNormGrads g;
  g.dresidual = {Tensor::empty(ctx(), {5, 6}), false};
  EXPECT_THROW(ops::layer_norm_backward(rec, x, gamma, st, y, g), Error);  // no residual to route it to
  EXPECT_THROW(nn::add_layer_norm(rec, nullptr, x, Tensor(), gamma, beta), Error);
  // No rows: nothing to normalise; wanted parameter gradients come out zero.
  const Tensor none = Tensor::empty(ctx(), {0, 6});
  const ops::LayerNormStats st0 = ops::layer_norm_stats(none);
  const Tensor y0 = nn::layer_norm(rec, nullptr, none, gamma, beta);
  const Tensor dg = Tensor::empty(ctx(), {6}), db = Tensor::empty(ctx(), {6});
  ops::LayerNormGrads g0;
  g0.dgamma = {dg, false};
  g0.dbeta = {db, false};
  ops::layer_norm_backward(rec, none, gamma, st0, none, g0);
  rec.submit_and_wait();
  EXPECT_EQ(y0.shape(), (Shape{0, 6}));
  EXPECT_EQ(dg.download<float>(), std::vector<float>(6, 0.0f));
  EXPECT_EQ(db.download<float>(), std::vector<float>(6, 0.0f));
}

}  // namespace
}  // namespace uniplane
