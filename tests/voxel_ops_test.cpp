// Per-voxel ops of the sparse 3D U-Net besides the convolution: channel concat (engine/ops/concat) and
// group norm (engine/ops/group_norm, with its fused residual + ReLU epilogue), against double references,
// with central finite differences for the group norm gradients (x, gamma, beta), odd shapes, several
// 256-row chunks and empty inputs.
//
// Tolerances: concat is a copy, compared exactly. Group norm forward 1e-5 + 1e-5 |y| (xhat is O(1));
// gradients 1e-5 * max|g| + 1e-4 |g| against central differences with h = 1e-6 on the double reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/nn/rng.h"
#include "engine/ops/concat.h"
#include "engine/ops/group_norm.h"
#include "tests/reference/compare.h"
#include "tests/reference/group_norm.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::max_abs;
using test::random_floats;
using test::widen;

class VoxelOps : public test::VkTest {};

TEST_F(VoxelOps, ConcatForwardAndBackward) {
  nn::Rng rng(1);
  for (auto [rows, c1, c2] :
       {std::tuple<int64_t, int64_t, int64_t>{37, 3, 17}, {1, 32, 5}, {500, 16, 16}, {0, 4, 3}}) {
    SCOPED_TRACE(std::to_string(rows) + " rows, " + std::to_string(c1) + " + " + std::to_string(c2));
    const auto av = random_floats(rng, size_t(rows * c1)), bv = random_floats(rng, size_t(rows * c2)),
               dyv = random_floats(rng, size_t(rows * (c1 + c2)));
    const Tensor a = Tensor::from(ctx(), {rows, c1}, av), b = Tensor::from(ctx(), {rows, c2}, bv),
                 y = Tensor::empty(ctx(), {rows, c1 + c2}), dy = Tensor::from(ctx(), {rows, c1 + c2}, dyv);
    for (bool accumulate : {false, true}) {
      const auto da0 = random_floats(rng, av.size()), db0 = random_floats(rng, bv.size());
      const Tensor da = Tensor::from(ctx(), {rows, c1}, da0), db = Tensor::from(ctx(), {rows, c2}, db0);
      vk::Recorder rec(ctx());
      ops::concat_columns(rec, a, b, y);
      ops::concat_columns_backward(rec, dy, {da, accumulate}, {db, accumulate});
      rec.submit_and_wait();
      const auto yg = y.download<float>(), dag = da.download<float>(), dbg = db.download<float>();
      for (int64_t i = 0; i < rows; ++i) {
        for (int64_t c = 0; c < c1; ++c) {
          EXPECT_EQ(yg[size_t(i * (c1 + c2) + c)], av[size_t(i * c1 + c)]);
          const float want = dyv[size_t(i * (c1 + c2) + c)] + (accumulate ? da0[size_t(i * c1 + c)] : 0.0f);
          EXPECT_EQ(dag[size_t(i * c1 + c)], want);
        }
        for (int64_t c = 0; c < c2; ++c) {
          EXPECT_EQ(yg[size_t(i * (c1 + c2) + c1 + c)], bv[size_t(i * c2 + c)]);
          const float want =
              dyv[size_t(i * (c1 + c2) + c1 + c)] + (accumulate ? db0[size_t(i * c2 + c)] : 0.0f);
          EXPECT_EQ(dbg[size_t(i * c2 + c)], want);
        }
      }
    }
  }
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::concat_columns(rec, Tensor::empty(ctx(), {3, 2}), Tensor::empty(ctx(), {4, 2}),
                                   Tensor::empty(ctx(), {3, 4})),
               Error);
}

TEST_F(VoxelOps, GroupNormForwardMatchesReference) {
  nn::Rng rng(2);
  for (auto [rows, c, g] :
       {std::tuple<int64_t, int64_t, int>{37, 12, 3}, {700, 32, 8}, {1, 5, 5}, {600, 17, 1}}) {
    SCOPED_TRACE(std::to_string(rows) + "x" + std::to_string(c) + " groups " + std::to_string(g));
    // An offset mean (3) and spread per channel, so centring and the Chan merge matter.
    auto xv = random_floats(rng, size_t(rows * c), 2, 4);
    const auto gv = random_floats(rng, size_t(c), 0.5, 1.5), bv = random_floats(rng, size_t(c));
    const Tensor x = Tensor::from(ctx(), {rows, c}, xv), gamma = Tensor::from(ctx(), {c}, gv),
                 beta = Tensor::from(ctx(), {c}, bv);
    const Tensor y = Tensor::empty(ctx(), {rows, c}), stats = Tensor::empty(ctx(), {int64_t(g), 2});
    vk::Recorder rec(ctx());
    ops::group_norm_forward(rec, x, gamma, beta, g, 1e-5f, y, stats);
    rec.submit_and_wait();
    EXPECT_TRUE(ref::all_close(
        y.download<float>(), ref::group_norm(widen(xv), rows, c, g, widen(gv), widen(bv), 1e-5), 1e-5, 1e-5));
  }
}

// The fused apply pass: relu?(norm(x) + residual), on rgba32f texels (C % 4 == 0, including a row view
// at a non-zero offset) and r32f texels (odd C), several apply row blocks and a partial last one.
TEST_F(VoxelOps, GroupNormEpilogueMatchesReference) {
  nn::Rng rng(12);
  for (auto [rows, c, g, first] : {std::tuple<int64_t, int64_t, int, int64_t>{37, 12, 3, 0},
                                   {301, 20, 4, 4},
                                   {13, 5, 5, 0},
                                   {600, 17, 1, 16}}) {
    for (bool with_residual : {false, true})
      for (bool relu : {false, true}) {
        SCOPED_TRACE(std::to_string(rows) + "x" + std::to_string(c) + " groups " + std::to_string(g) +
                     " from row " + std::to_string(first) + (with_residual ? " +residual" : "") +
                     (relu ? " relu" : ""));
        const auto xv = random_floats(rng, size_t((rows + first) * c), 2, 4),
                   rv = random_floats(rng, size_t(rows * c), -2, 2);
        const auto gv = random_floats(rng, size_t(c), 0.5, 1.5), bv = random_floats(rng, size_t(c));
        const Tensor x_all = Tensor::from(ctx(), {rows + first, c}, xv);
        const Tensor x = x_all.slice(first, first + rows), gamma = Tensor::from(ctx(), {c}, gv),
                     beta = Tensor::from(ctx(), {c}, bv);
        const Tensor res = with_residual ? Tensor::from(ctx(), {rows, c}, rv) : Tensor();
        const Tensor y = Tensor::empty(ctx(), {rows, c}), stats = Tensor::empty(ctx(), {int64_t(g), 2});
        vk::Recorder rec(ctx());
        ops::group_norm_forward(rec, x, gamma, beta, g, 1e-5f, y, stats, {res, relu});
        rec.submit_and_wait();
        const auto xw = widen(xv);
        const std::vector<double> xd(xw.begin() + first * c, xw.end());
        auto want = ref::group_norm(xd, rows, c, g, widen(gv), widen(bv), 1e-5);
        for (size_t i = 0; i < want.size(); ++i) {
          if (with_residual) want[i] += rv[i];
          if (relu) want[i] = std::max(want[i], 0.0);
        }
        EXPECT_TRUE(ref::all_close(y.download<float>(), want, 1e-5, 1e-5));
      }
  }
  vk::Recorder rec(ctx());
  const Tensor x = Tensor::empty(ctx(), {5, 8}), p = Tensor::from(ctx(), {8}, std::vector<float>(8, 1.0f));
  EXPECT_THROW(ops::group_norm_forward(rec, x, p, p, 2, 1e-5f, Tensor::empty(ctx(), {5, 8}),
                                       Tensor::empty(ctx(), {2, 2}), {Tensor::empty(ctx(), {4, 8}), true}),
               Error);
}

TEST_F(VoxelOps, GroupNormGradientsMatchFiniteDifferences) {
  nn::Rng rng(3);
  for (auto [rows, c, g] : {std::tuple<int64_t, int64_t, int>{29, 6, 2}, {300, 4, 2}, {3, 3, 1}}) {
    for (bool accumulate : {false, true}) {
      SCOPED_TRACE(std::to_string(rows) + "x" + std::to_string(c) + " groups " + std::to_string(g) +
                   (accumulate ? " accumulate" : ""));
      const auto xv = random_floats(rng, size_t(rows * c)), gv = random_floats(rng, size_t(c), 0.5, 1.5),
                 bv = random_floats(rng, size_t(c)), rv = random_floats(rng, size_t(rows * c));
      const float eps = 1e-3f;
      const Tensor x = Tensor::from(ctx(), {rows, c}, xv), gamma = Tensor::from(ctx(), {c}, gv),
                   beta = Tensor::from(ctx(), {c}, bv), dy = Tensor::from(ctx(), {rows, c}, rv);
      const Tensor y = Tensor::empty(ctx(), {rows, c}), stats = Tensor::empty(ctx(), {int64_t(g), 2});
      const auto dx0 = random_floats(rng, xv.size()), dg0 = random_floats(rng, size_t(c)),
                 db0 = random_floats(rng, size_t(c));
      const Tensor dx = Tensor::from(ctx(), {rows, c}, dx0), dgamma = Tensor::from(ctx(), {c}, dg0),
                   dbeta = Tensor::from(ctx(), {c}, db0);
      vk::Recorder rec(ctx());
      ops::group_norm_forward(rec, x, gamma, beta, g, eps, y, stats);
      ops::group_norm_backward(rec, x, gamma, stats, g, dy,
                               {{dx, accumulate}, {dgamma, accumulate}, {dbeta, accumulate}});
      rec.submit_and_wait();
      auto xd = widen(xv), gd = widen(gv), bd = widen(bv);
      const auto loss = [&] {
        const auto yy = ref::group_norm(xd, rows, c, g, gd, bd, double(eps));
        double l = 0;
        for (size_t i = 0; i < yy.size(); ++i) l += rv[i] * yy[i];
        return l;
      };
      const auto fd = [&](std::vector<double>& p, const std::vector<float>& base) {
        std::vector<double> out(p.size());
        for (size_t i = 0; i < p.size(); ++i) {
          const double keep = p[i], h = 1e-6;
          p[i] = keep + h;
          const double lp = loss();
          p[i] = keep - h;
          const double lm = loss();
          p[i] = keep;
          out[i] = (lp - lm) / (2 * h) + (accumulate ? base[i] : 0.0f);
        }
        return out;
      };
      const auto gx = fd(xd, dx0), gg = fd(gd, dg0), gb = fd(bd, db0);
      EXPECT_TRUE(ref::all_close(dx.download<float>(), gx, 1e-5 * max_abs(gx), 1e-4)) << "dx";
      EXPECT_TRUE(ref::all_close(dgamma.download<float>(), gg, 1e-5 * max_abs(gg), 1e-4)) << "dgamma";
      EXPECT_TRUE(ref::all_close(dbeta.download<float>(), gb, 1e-5 * max_abs(gb), 1e-4)) << "dbeta";
    }
  }
}

TEST_F(VoxelOps, GroupNormEmptyAndBadInput) {
  const Tensor x = Tensor::empty(ctx(), {0, 8}),
               gamma = Tensor::from(ctx(), {8}, std::vector<float>(8, 1.0f)),
               beta = Tensor::from(ctx(), {8}, std::vector<float>(8, 0.0f)), y = Tensor::empty(ctx(), {0, 8}),
               stats = Tensor::empty(ctx(), {4, 2}), dy = Tensor::empty(ctx(), {0, 8}),
               dx = Tensor::empty(ctx(), {0, 8});
  const Tensor dgamma = Tensor::from(ctx(), {8}, std::vector<float>(8, 7.0f)),
               dbeta = Tensor::from(ctx(), {8}, std::vector<float>(8, 7.0f));
  vk::Recorder rec(ctx());
  ops::group_norm_forward(rec, x, gamma, beta, 4, 1e-5f, y, stats);
  ops::group_norm_backward(rec, x, gamma, stats, 4, dy, {{dx, false}, {dgamma, false}, {dbeta, false}});
  rec.submit_and_wait();
  for (float v : dgamma.download<float>()) EXPECT_EQ(v, 0.0f);
  for (float v : dbeta.download<float>()) EXPECT_EQ(v, 0.0f);
  vk::Recorder rec2(ctx());
  EXPECT_THROW(ops::group_norm_forward(rec2, Tensor::empty(ctx(), {5, 8}), gamma, beta, 3, 1e-5f,
                                       Tensor::empty(ctx(), {5, 8}), Tensor::empty(ctx(), {3, 2})),
               Error);
}

}  // namespace
}  // namespace uniplane
