// Per-voxel ops of the sparse 3D U-Net besides the convolution: channel concat (engine/ops/concat), compared
// exactly (it is a copy), and what the op harness's group norm cases (tests/ops/group_norm.cpp: forward,
// epilogue, gradients against central differences) cannot say: gradients accumulated onto a base (to
// 1e-6: one float addition), empty inputs and bad arguments.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/nn/rng.h"
#include "engine/ops/concat.h"
#include "engine/ops/group_norm.h"
#include "tests/reference/compare.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::random_floats;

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

// Gradients accumulated onto given values: the overwritten gradients (checked against central differences
// in the op harness) plus the base.
TEST_F(VoxelOps, GroupNormBackwardAccumulates) {
  nn::Rng rng(3);
  const int64_t rows = 300, c = 4;
  const int g = 2;
  const auto xv = random_floats(rng, size_t(rows * c)), gv = random_floats(rng, size_t(c), 0.5, 1.5),
             bv = random_floats(rng, size_t(c)), rv = random_floats(rng, size_t(rows * c));
  const Tensor x = Tensor::from(ctx(), {rows, c}, xv), gamma = Tensor::from(ctx(), {c}, gv),
               beta = Tensor::from(ctx(), {c}, bv), dy = Tensor::from(ctx(), {rows, c}, rv);
  const Tensor y = Tensor::empty(ctx(), {rows, c}), stats = Tensor::empty(ctx(), {int64_t(g), 2});
  const std::vector<std::vector<float>> base{random_floats(rng, xv.size()), random_floats(rng, size_t(c)),
                                             random_floats(rng, size_t(c))};
  std::vector<std::vector<float>> got[2];
  for (const bool accumulate : {false, true}) {
    const std::vector<Tensor> d{Tensor::from(ctx(), {rows, c}, base[0]), Tensor::from(ctx(), {c}, base[1]),
                                Tensor::from(ctx(), {c}, base[2])};
    vk::Recorder rec(ctx());
    ops::group_norm_forward(rec, x, gamma, beta, g, 1e-3f, y, stats);
    ops::group_norm_backward(rec, x, gamma, stats, g, dy,
                             {{d[0], accumulate}, {d[1], accumulate}, {d[2], accumulate}});
    rec.submit_and_wait();
    for (const Tensor& t : d) got[accumulate].push_back(t.download<float>());
  }
  for (size_t k = 0; k < 3; ++k)
    EXPECT_TRUE(ref::accumulated_onto(got[1][k], got[0][k], base[k])) << "gradient " << k;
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
  // A residual of another shape than x.
  EXPECT_THROW(ops::group_norm_forward(rec2, Tensor::empty(ctx(), {5, 8}), gamma, beta, 2, 1e-5f,
                                       Tensor::empty(ctx(), {5, 8}), Tensor::empty(ctx(), {2, 2}),
                                       {Tensor::empty(ctx(), {4, 8}), true}),
               Error);
}

}  // namespace
}  // namespace uniplane
