// The tape wrappers of the coarse-to-fine level pieces (engine/nn/functional_backproject.h,
// engine/nn/functional_volume.h) and the backward of repeat_children (engine/ops/volume.h):
//  - repeat_children_backward against a plain loop, overwritten and accumulated;
//  - the chain features -> backproject, parent -> repeat_children, [children | mean | std | count | depth]
//    -> level_input -> MSE against a target, features and parent tracked, against central differences
//    (h = 1e-5) of the same chain on the double references (tests/reference/backproject.h,
//    tests/reference/level_input.h semantics); a second chain with only the features tracked at level 0.
// Tolerance 2e-4 · max|g| + 1e-3 |g| (the float std of back-projection, as tests/backproject_test.cpp).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "engine/nn/functional_backproject.h"
#include "engine/nn/functional_losses.h"
#include "engine/nn/functional_volume.h"
#include "engine/nn/rng.h"
#include "engine/ops/volume.h"
#include "tests/reference/backproject.h"
#include "tests/reference/compare.h"
#include "tests/reference/losses.h"
#include "tests/support/box_room.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::max_abs;
using test::random_floats;
using test::widen;

class VolumeTape : public test::VkTest {};

TEST_F(VolumeTape, RepeatChildrenBackwardSumsTheEightChildren) {
  nn::Rng rng(3);
  const int64_t m = 13, c = 5;
  const auto dchild = random_floats(rng, size_t(8 * m * c)), old = random_floats(rng, size_t(m * c));
  for (bool accumulate : {false, true}) {
    const Tensor dp = Tensor::from(ctx(), {m, c}, old, "dp");
    vk::Recorder rec(ctx());
    ops::repeat_children_backward(rec, Tensor::from(ctx(), {8 * m, c}, dchild, "dchild"), {dp, accumulate});
    rec.submit_and_wait();
    std::vector<double> want(size_t(m * c), 0.0);
    for (int64_t i = 0; i < m; ++i)
      for (int64_t k = 0; k < c; ++k) {
        double s = accumulate ? old[size_t(i * c + k)] : 0.0;
        for (int64_t o = 0; o < 8; ++o) s += dchild[size_t((8 * i + o) * c + k)];
        want[size_t(i * c + k)] = s;
      }
    EXPECT_TRUE(ref::all_close(dp.download<float>(), want, 1e-5, 1e-6));
  }
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::repeat_children_backward(rec, Tensor::empty(ctx(), {15, c}, DType::f32, "bad"),
                                             {Tensor::empty(ctx(), {2, c}, DType::f32, "dp")}),
               Error);
}

ops::BackprojectView make_view(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, double f, int width,
                               int height) {
  const Eigen::Matrix4d w2c = test::look_at(eye, target).inverse();
  ops::BackprojectView v;
  v.K = {f, 0, 0.5 * (width - 1) + 0.31, 0, 1.07 * f, 0.5 * (height - 1) - 0.17, 0, 0, 1};
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) v.world_to_camera[size_t(r * 4 + k)] = w2c(r, k);
  return v;
}

// `voxels` random voxels of a 12³ fragment at 10 cm seen by `views` cameras 1.2-2 m away (borderline
// validity redrawn, so float and double agree on which views count); feature maps in [-1, 1].
ref::BackprojectInput make_problem(unsigned seed, int views, int height, int width, int channels,
                                   int voxels) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  ref::BackprojectInput in;
  in.grid = ops::FragmentGrid{{0.3, -0.2, 0.1}, 0.1, {12, 12, 12}};
  in.views = views;
  in.height = height;
  in.width = width;
  in.channels = channels;
  const Eigen::Vector3d centre(0.85, 0.35, 0.65);
  for (int v = 0; v < views; ++v) {
    const Eigen::Vector3d target = centre + 0.4 * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    const double az = 2 * M_PI * u(rng), el = 0.6 * (u(rng) - 0.5), r = 1.2 + 0.8 * u(rng);
    const Eigen::Vector3d eye =
        centre + r * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    in.cameras.push_back(make_view(eye, target, 0.9 * width, width, height));
  }
  for (int i = 0; i < views * height * width * channels; ++i)
    in.features.push_back(double(float(2 * u(rng) - 1)));
  std::uniform_int_distribution<int32_t> coord(0, 11);
  while (int(in.coords.size()) < voxels) {
    ref::BackprojectInput one = in;
    one.coords = {{coord(rng), coord(rng), coord(rng), 0}};
    if (!ref::backproject(one).ambiguous[0]) in.coords.push_back(one.coords[0]);
  }
  return in;
}

// [repeat(parent) | mean | std | count | depth] rows in double.
std::vector<double> ref_level_input(const std::vector<double>& parent, int64_t cp,
                                    const ref::BackprojectOutput& bp, int64_t c) {
  std::vector<double> rows;
  for (size_t n = 0; n < bp.count.size(); ++n) {
    for (int64_t k = 0; k < cp; ++k) rows.push_back(parent[(n / 8) * size_t(cp) + size_t(k)]);
    for (int64_t k = 0; k < c; ++k) rows.push_back(bp.mean[n * size_t(c) + size_t(k)]);
    for (int64_t k = 0; k < c; ++k) rows.push_back(bp.std[n * size_t(c) + size_t(k)]);
    rows.push_back(double(bp.count[n]));
    rows.push_back(bp.depth[n]);
  }
  return rows;
}

TEST_F(VolumeTape, LevelChainGradientsMatchFiniteDifferences) {
  for (int64_t cp : {int64_t(0), int64_t(3)}) {
    SCOPED_TRACE("parent channels " + std::to_string(cp));
    const int views = 3, h = 7, w = 11, c = 4, m = 5;
    ref::BackprojectInput in = make_problem(unsigned(5 + cp), views, h, w, c, 8 * m);
    const int64_t n = 8 * m, width = cp + 2 * c + 2;
    nn::Rng rng(uint64_t(17 + cp));
    const auto parent_v = random_floats(rng, size_t(m * std::max<int64_t>(cp, 1)));
    const auto target_v = random_floats(rng, size_t(n * width));
    std::vector<float> feat_v(in.features.begin(), in.features.end());
    std::vector<int32_t> flat;
    for (const auto& k : in.coords) flat.insert(flat.end(), k.begin(), k.end());
    const ops::VoxelLevel level{1, Tensor::from(ctx(), {n, 4}, flat, "coords")};
    const Tensor features = Tensor::from(ctx(), {views, h, w, c}, feat_v, "features");
    const Tensor parent = cp > 0 ? Tensor::from(ctx(), {m, cp}, parent_v, "parent") : Tensor();
    const Tensor target = Tensor::from(ctx(), {n, width}, target_v, "target");

    nn::Tape tape(ctx());
    tape.track(features);
    if (cp > 0) tape.track(parent);
    vk::Recorder rec(ctx());
    const ops::BackprojectResult bp = nn::backproject(rec, &tape, in.grid, level, features, in.cameras);
    const Tensor children = cp > 0 ? nn::repeat_children(rec, &tape, parent) : Tensor();
    const Tensor x = nn::level_input(rec, &tape, children, bp);
    const Tensor loss = nn::mse_loss(rec, &tape, x, target);
    tape.backward(rec, loss);
    rec.submit_and_wait();

    std::vector<double> parent_d = widen(parent_v);
    const auto ref_loss = [&] {
      return ref::mse(ref_level_input(parent_d, cp, ref::backproject(in), c), widen(target_v));
    };
    EXPECT_NEAR(loss.download<float>()[0], ref_loss(), 1e-4 * std::max(1.0, ref_loss()));
    const auto counts = ref::backproject(in).count;
    ASSERT_GT(std::count_if(counts.begin(), counts.end(), [](int32_t k) { return k > 1; }), 4)
        << "the check needs voxels seen by several views";
    const auto fd_of = [&](std::vector<double>& p) {
      return ref::central_difference_in_place(p, 1e-5, ref_loss);
    };
    const Tensor* gf = tape.find_grad(features);
    ASSERT_NE(gf, nullptr);
    const auto want_f = fd_of(in.features);
    EXPECT_GT(max_abs(want_f), 1e-4);
    EXPECT_TRUE(ref::all_close(gf->download<float>(), want_f, 2e-4 * max_abs(want_f), 1e-3));
    if (cp > 0) {
      const Tensor* gp = tape.find_grad(parent);
      ASSERT_NE(gp, nullptr);
      const auto want_p = fd_of(parent_d);
      EXPECT_TRUE(ref::all_close(gp->download<float>(), want_p, 2e-4 * max_abs(want_p), 1e-3));
    }
  }
}

}  // namespace
}  // namespace uniplane
