// ops::bilinear_sample's backward against the double references (tests/reference/bilinear_sample.h) on
// fixed seeds and the shapes and points of tests/support/bilinear_cases.h, overwrite and accumulate,
// bit-identical repeated backwards; pixel centres; empty P; a crowded cell at the loop limit; bad shapes.
// The forward on every shape and the tape wrapper's gradients against central differences are op-harness
// cases (tests/ops/bilinear_sample.cpp).
//
// Tolerances: the forward sums 4 products of weights and values below 1 in float: atol 1e-6. The image
// gradient sums up to a few dozen weighted upstream values below 1 in float: atol 1e-5. The point gradient
// sums C products of differences below 2: atol 2e-5 + 1e-5 relative.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "engine/nn/functional_bilinear_sample.h"
#include "engine/nn/rng.h"
#include "engine/ops/bilinear_sample.h"
#include "engine/ops/cell_binning.h"
#include "engine/tensor.h"
#include "engine/vk/recorder.h"
#include "tests/reference/bilinear_sample.h"
#include "tests/reference/compare.h"
#include "tests/reference/losses.h"
#include "tests/support/bilinear_cases.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::random_floats;
using test::widen;

class BilinearSample : public test::VkTest {};

using test::mixed_points;
const std::vector<ref::BilinearShape>& kShapes = test::bilinear_shapes();

ops::BilinearSampleOptions options_of(const ref::BilinearShape& s) {
  return {s.border ? ops::SamplePadding::border : ops::SamplePadding::zeros};
}

TEST_F(BilinearSample, PixelCentresReadTheTexel) {
  const ref::BilinearShape s{1, 3, 5, 2, 15, false};
  nn::Rng rng(6);
  const auto iv = random_floats(rng, size_t(s.h * s.w * s.c));
  std::vector<float> pv;
  for (int y = 0; y < s.h; ++y)
    for (int x = 0; x < s.w; ++x) pv.insert(pv.end(), {float(x), float(y)});
  const Tensor image = Tensor::from(ctx(), {1, s.h, s.w, s.c}, iv, "image");
  const Tensor points = Tensor::from(ctx(), {1, s.p, 2}, pv, "points");
  const Tensor out = Tensor::empty(ctx(), {1, s.p, s.c}, DType::f32, "out");
  vk::Recorder rec(ctx());
  ops::bilinear_sample(rec, image, points, out);
  rec.submit_and_wait();
  EXPECT_EQ(out.download<float>(), iv);  // exact: weight 1 on the texel, 0 elsewhere
}

TEST_F(BilinearSample, BackwardMatchesReferenceAndIsBitIdentical) {
  nn::Rng rng(7);
  for (const auto& s : kShapes) {
    for (const bool accumulate : {false, true}) {
      SCOPED_TRACE(::testing::Message() << s.n << "x" << s.h << "x" << s.w << "x" << s.c << " P" << s.p
                                        << (s.border ? " border" : " zeros") << " acc " << accumulate);
      const auto iv = random_floats(rng, size_t(s.n * s.h * s.w * s.c));
      auto pv = mixed_points(rng, s.n, s.p, s.h, s.w);
      // Crowd one pixel so the per-cell sort and fixed-order sum matter.
      for (int64_t e = 0; e < s.n * s.p; e += 3)
        pv[size_t(2 * e)] = 0.25f + 0.01f * float(e % 7), pv[size_t(2 * e + 1)] = 0.5f * float(s.h > 1);
      const auto gv = random_floats(rng, size_t(s.n * s.p * s.c));
      const auto base_i = random_floats(rng, iv.size()), base_p = random_floats(rng, pv.size());
      const Tensor image = Tensor::from(ctx(), {s.n, s.h, s.w, s.c}, iv, "image");
      const Tensor points = Tensor::from(ctx(), {s.n, s.p, 2}, pv, "points");
      const Tensor grad_out = Tensor::from(ctx(), {s.n, s.p, s.c}, gv, "grad_out");
      std::vector<float> first_i, first_p;
      for (int run = 0; run < 2; ++run) {
        const Tensor di = Tensor::from(ctx(), image.shape(), base_i, "dimage");
        const Tensor dp = Tensor::from(ctx(), points.shape(), base_p, "dpoints");
        vk::Recorder rec(ctx());
        ops::bilinear_sample_backward(rec, image, points, grad_out, {{di, accumulate}, {dp, accumulate}},
                                      options_of(s));
        rec.submit_and_wait();
        const auto gi = di.download<float>(), gp = dp.download<float>();
        if (run == 1) {
          EXPECT_EQ(gi, first_i);
          EXPECT_EQ(gp, first_p);
          continue;
        }
        first_i = gi;
        first_p = gp;
        auto want_i = ref::bilinear_sample_grad_image(s, widen(pv), widen(gv));
        auto want_p = ref::bilinear_sample_grad_points(s, widen(iv), widen(pv), widen(gv));
        if (accumulate) {
          for (size_t i = 0; i < want_i.size(); ++i) want_i[i] += base_i[i];
          for (size_t i = 0; i < want_p.size(); ++i) want_p[i] += base_p[i];
        }
        EXPECT_TRUE(ref::all_close(gi, want_i, 1e-5, 0));
        EXPECT_TRUE(ref::all_close(gp, want_p, 2e-5, 1e-5));
      }
    }
  }
}

TEST_F(BilinearSample, EmptyPointsGiveZeroImageGradient) {
  const Tensor image = Tensor::from(ctx(), {2, 3, 5, 3}, std::vector<float>(90, 1.0f), "image");
  const Tensor points = Tensor::empty(ctx(), {2, 0, 2}, DType::f32, "points");
  const Tensor out = Tensor::empty(ctx(), {2, 0, 3}, DType::f32, "out");
  const Tensor di = Tensor::from(ctx(), image.shape(), std::vector<float>(90, 7.0f), "dimage");
  vk::Recorder rec(ctx());
  ops::bilinear_sample(rec, image, points, out);
  ops::bilinear_sample_backward(rec, image, points, out, {{di, false}, {}});
  rec.submit_and_wait();
  EXPECT_EQ(di.download<float>(), std::vector<float>(90, 0.0f));
}

// On a loop-limited device (llvmpipe) a corner cell may hold ops::max_entries_per_cell() samples: that many
// still give the reference gradient; one more turns the 4 texels the cell touches into NaN (a visible
// refusal), the others stay exact.
TEST_F(BilinearSample, CrowdedCellAtTheLoopLimit) {
  const uint32_t max_cell = ops::max_entries_per_cell(ctx().caps());
  if (max_cell == UINT32_MAX) GTEST_SKIP() << "no loop limit on this device";
  for (const uint32_t crowd : {max_cell, max_cell + 1}) {
    SCOPED_TRACE(crowd);
    const ref::BilinearShape s{1, 3, 4, 2, int64_t(crowd) + 2, false};
    nn::Rng rng(13);
    std::vector<float> pv;
    for (uint32_t i = 0; i < crowd; ++i) pv.insert(pv.end(), {float(1.0 + rng.uniform(0.1, 0.9)), 0.5f});
    pv.insert(pv.end(), {2.5f, 1.5f, 0.25f, 1.75f});  // elsewhere
    const auto gv = random_floats(rng, size_t(s.p * s.c));
    const Tensor image = Tensor::empty(ctx(), {1, s.h, s.w, s.c}, DType::f32, "image");
    const Tensor points = Tensor::from(ctx(), {1, s.p, 2}, pv, "points");
    const Tensor grad_out = Tensor::from(ctx(), {1, s.p, s.c}, gv, "grad_out");
    const Tensor di = Tensor::empty(ctx(), image.shape(), DType::f32, "dimage");
    vk::Recorder rec(ctx());
    ops::bilinear_sample_backward(rec, image, points, grad_out, {{di, false}, {}});
    rec.submit_and_wait();
    const auto got = di.download<float>();
    const auto want = ref::bilinear_sample_grad_image(s, widen(pv), widen(gv));
    for (int64_t y = 0; y < s.h; ++y)
      for (int64_t x = 0; x < s.w; ++x)
        for (int64_t c = 0; c < s.c; ++c) {
          const size_t i = size_t((y * s.w + x) * s.c + c);
          const bool touched = (x == 1 || x == 2) && (y == 0 || y == 1);
          if (crowd > max_cell && touched)
            EXPECT_TRUE(std::isnan(got[i])) << x << "," << y;
          else
            EXPECT_NEAR(got[i], want[i], 1e-4 * std::max(1.0, std::abs(want[i]))) << x << "," << y;
        }
  }
}

TEST_F(BilinearSample, RejectsBadShapes) {
  const Tensor image = Tensor::empty(ctx(), {2, 3, 5, 3}, DType::f32, "image");
  const Tensor points = Tensor::empty(ctx(), {2, 4, 2}, DType::f32, "points");
  const Tensor out = Tensor::empty(ctx(), {2, 4, 3}, DType::f32, "out");
  const Tensor bad = Tensor::empty(ctx(), {1, 4, 2}, DType::f32, "bad");
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::bilinear_sample(rec, image, bad, out), Error);
  EXPECT_THROW(ops::bilinear_sample(rec, image, points, bad), Error);
  EXPECT_THROW(ops::bilinear_sample(rec, bad, points, out), Error);
  EXPECT_THROW(ops::bilinear_sample_backward(rec, image, points, bad, {{image, false}, {}}), Error);
}

}  // namespace
}  // namespace uniplane
