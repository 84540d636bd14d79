// Back-projection (engine/ops/backproject.h) against the double-precision reference
// (tests/reference/backproject.h): forward on random voxels, cameras and feature maps with odd sizes
// (scalar and vec4 channel paths), voxels seen by no view, by one and by several (asserted present); the
// backward against the reference and against central finite differences of the reference's loss, std
// term included; a validity box wider than the map (border sampling); determinism; the ε behaviour;
// argument checks.
//
// Tolerances (features and gradients of the loss in [-1, 1]): mean 2e-5, std 2e-4 (float rounding of the
// variance divided by 2·sqrt(ε + var) at ε = 1e-6), depth 2e-5, gradients 2e-4 + 1e-3 relative.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <optional>
#include <random>

#include "engine/ops/backproject.h"
#include "engine/ops/basic.h"
#include "engine/ops/cell_binning.h"
#include "engine/tensor.h"
#include "tests/reference/backproject.h"
#include "tests/reference/compare.h"
#include "tests/reference/losses.h"
#include "tests/support/box_room.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::VkTest;

class Backproject : public VkTest {};

struct Problem {
  ref::BackprojectInput in;
  std::vector<float> features;  // the float values the GPU sees; in.features holds the same values
};

ops::BackprojectView make_view(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, double f, int width,
                               int height) {
  const Eigen::Matrix4d w2c = test::look_at(eye, target).inverse();
  ops::BackprojectView v;
  v.K = {f, 0, 0.5 * (width - 1) + 0.31, 0, 1.07 * f, 0.5 * (height - 1) - 0.17, 0, 0, 1};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) v.world_to_camera[size_t(r * 4 + c)] = w2c(r, c);
  for (int c = 0; c < 3; ++c) v.world_to_camera[size_t(12 + c)] = 0;
  v.world_to_camera[15] = 1;
  return v;
}

// `voxels` random voxels (level `stride`) of a 12³ fragment at 10 cm, seen by `views` cameras that look
// at random points of it from 1.2-2 m (the first from inside the volume when views >= 3, so some voxels
// are behind it); narrow fields of view so coverage varies. Voxels whose validity is borderline in some
// view (reference margin) are redrawn.
Problem make_problem(unsigned seed, int views, int height, int width, int channels, int voxels,
                     int stride = 1, double eps = 1e-6,
                     std::optional<std::array<double, 4>> valid_box = std::nullopt) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Problem p;
  auto& in = p.in;
  in.grid = ops::FragmentGrid{{0.3, -0.2, 0.1}, 0.1, {12, 12, 12}};
  in.views = views;
  in.height = height;
  in.width = width;
  in.channels = channels;
  in.eps = eps;
  in.valid_box = valid_box;
  const Eigen::Vector3d centre(0.3 + 0.55, -0.2 + 0.55, 0.1 + 0.55);
  for (int v = 0; v < views; ++v) {
    const Eigen::Vector3d target = centre + 0.4 * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    Eigen::Vector3d eye;
    if (v == 2) {
      eye = centre + Eigen::Vector3d(0.05, 0.03, 0.02);  // inside: half the voxels are behind it
    } else {
      const double az = 2 * M_PI * u(rng), el = 0.6 * (u(rng) - 0.5), r = 1.2 + 0.8 * u(rng);
      eye = centre +
            r * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
    in.cameras.push_back(make_view(eye, target, 0.9 * width, width, height));
  }
  p.features.resize(size_t(views) * size_t(height) * size_t(width) * size_t(channels));
  for (float& f : p.features) f = float(2 * u(rng) - 1);
  in.features.assign(p.features.begin(), p.features.end());
  std::uniform_int_distribution<int32_t> coord(0, 11 / stride);
  while (int(in.coords.size()) < voxels) {
    ref::BackprojectInput one = in;
    one.coords = {{stride * coord(rng), stride * coord(rng), stride * coord(rng), 0}};
    if (!ref::backproject(one).ambiguous[0]) in.coords.push_back(one.coords[0]);
  }
  return p;
}

struct Gpu {
  Tensor coords, features;
  ops::VoxelLevel level;
  ops::BackprojectResult out;
};

Gpu run_forward(vk::Context& ctx, const Problem& p, int stride = 1) {
  const auto& in = p.in;
  Gpu g;
  std::vector<int32_t> flat;
  for (const auto& c : in.coords) flat.insert(flat.end(), c.begin(), c.end());
  g.level = ops::VoxelLevel{stride, Tensor::from(ctx, {int64_t(in.coords.size()), 4}, flat, "coords")};
  g.features = Tensor::from(ctx, {in.views, in.height, in.width, in.channels}, p.features, "features");
  vk::Recorder rec(ctx);
  ops::BackprojectOptions opt;
  opt.std_epsilon = in.eps;
  opt.valid_box = in.valid_box;
  g.out = ops::backproject(rec, in.grid, g.level, g.features, in.cameras, opt);
  rec.submit_and_wait();
  return g;
}

std::vector<float> run_backward(vk::Context& ctx, const Problem& p, const Gpu& g,
                                const std::vector<float>& gm, const std::vector<float>& gs) {
  const int64_t N = int64_t(p.in.coords.size()), C = p.in.channels;
  Tensor tgm = Tensor::from(ctx, {N, C}, gm, "grad_mean"), tgs = Tensor::from(ctx, {N, C}, gs, "grad_std");
  Tensor grad = Tensor::empty(ctx, g.features.shape(), DType::f32, "grad_features");
  vk::Recorder rec(ctx);
  ops::BackprojectOptions opt;
  opt.valid_box = p.in.valid_box;
  ops::backproject_backward(rec, p.in.grid, g.level, g.features, p.in.cameras, g.out, tgm, tgs, grad, opt);
  rec.submit_and_wait();
  return grad.download<float>();
}

std::vector<float> random_floats(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

struct Coverage {
  int none = 0, one = 0, several = 0;
};
Coverage coverage(const std::vector<int32_t>& count) {
  Coverage c;
  for (int32_t k : count) (k == 0 ? c.none : k == 1 ? c.one : c.several)++;
  return c;
}

void expect_forward_matches(const Problem& p, const Gpu& g, const ref::BackprojectOutput& want) {
  EXPECT_EQ(g.out.count.download<int32_t>(), want.count);
  EXPECT_TRUE(ref::all_close(g.out.mean.download<float>(), want.mean, 2e-5, 1e-5));
  EXPECT_TRUE(ref::all_close(g.out.std.download<float>(), want.std, 2e-4, 1e-4));
  EXPECT_TRUE(ref::all_close(g.out.depth.download<float>(), want.depth, 2e-5, 1e-4));
  (void)p;
}

struct Config {
  unsigned seed;
  int views, height, width, channels, voxels, stride;
};

TEST_F(Backproject, ForwardMatchesReference) {
  for (const Config& c :
       {Config{1, 3, 7, 11, 5, 37, 1}, Config{2, 9, 13, 17, 8, 211, 2}, Config{3, 4, 5, 3, 1, 50, 1},
        Config{7, 3, 9, 13, 21, 41, 1}, Config{8, 3, 7, 11, 24, 53, 2}, Config{4, 1, 9, 6, 7, 23, 1}}) {
    SCOPED_TRACE("seed " + std::to_string(c.seed));
    const Problem p = make_problem(c.seed, c.views, c.height, c.width, c.channels, c.voxels, c.stride);
    const auto want = ref::backproject(p.in);
    const Gpu g = run_forward(ctx(), p, c.stride);
    expect_forward_matches(p, g, want);
    const Coverage cov = coverage(want.count);
    // Few narrow views: every case present; many views: several views dominate.
    if (c.views <= 4) {
      EXPECT_GT(cov.none, 0);
      EXPECT_GT(cov.one, 0);
    }
    if (c.views > 1) {
      EXPECT_GT(cov.several, 0);
    }
    // Unseen voxels are all zeros; a voxel seen once has std sqrt(ε).
    const auto mean = g.out.mean.download<float>(), sd = g.out.std.download<float>();
    const auto depth = g.out.depth.download<float>();
    for (size_t n = 0; n < want.count.size(); ++n)
      for (int ch = 0; ch < c.channels; ++ch) {
        const size_t i = n * size_t(c.channels) + size_t(ch);
        if (want.count[n] == 0) {
          ASSERT_EQ(mean[i], 0.0f);
          ASSERT_EQ(sd[i], 0.0f);
          ASSERT_EQ(depth[n], 0.0f);
        }
        if (want.count[n] == 1) {
          ASSERT_NEAR(sd[i], 1e-3, 1e-6);
        }
      }
  }
}

TEST_F(Backproject, BackwardMatchesFiniteDifferences) {
  // C = 5, 7x11 maps, 3 views, 37 voxels (some seen by none, by one, by several).
  const Problem p = make_problem(1, 3, 7, 11, 5, 37);
  const size_t NC = p.in.coords.size() * size_t(p.in.channels);
  const auto gm = random_floats(NC, 11), gs = random_floats(NC, 12);
  const std::vector<double> gmd(gm.begin(), gm.end()), gsd(gs.begin(), gs.end());
  const auto want = ref::backproject_backward(p.in, gmd, gsd);
  const Coverage cov = coverage(ref::backproject(p.in).count);
  ASSERT_GT(cov.none, 0);
  ASSERT_GT(cov.one, 0);
  ASSERT_GT(cov.several, 0);

  // Central differences of the double loss, every feature-map entry.
  ref::BackprojectInput q = p.in;
  const std::vector<double> fd =
      ref::central_difference_in_place(q.features, 1e-5, [&] { return ref::backproject_loss(q, gmd, gsd); });
  std::vector<float> want_f(want.begin(), want.end());
  EXPECT_TRUE(ref::all_close(want_f, fd, 1e-6, 1e-5))
      << "the reference backward disagrees with finite differences";
  size_t nonzero = 0;
  for (double x : fd) nonzero += std::abs(x) > 1e-3;
  EXPECT_GT(nonzero, fd.size() / 10) << "the check must touch many texels";

  const Gpu g = run_forward(ctx(), p);
  const auto got = run_backward(ctx(), p, g, gm, gs);
  EXPECT_TRUE(ref::all_close(got, fd, 2e-4, 1e-3));
  EXPECT_TRUE(ref::all_close(got, want, 2e-4, 1e-3));

  // The std term alone, so the comparison cannot pass on the mean term only.
  const std::vector<float> zeros(NC, 0.0f);
  const auto want_std = ref::backproject_backward(p.in, std::vector<double>(NC, 0.0), gsd);
  EXPECT_TRUE(ref::all_close(run_backward(ctx(), p, g, zeros, gs), want_std, 2e-4, 1e-3));
}

TEST_F(Backproject, BackwardLargerVec4AndDeterministic) {
  const Problem p = make_problem(2, 9, 13, 17, 8, 211, 2);
  const size_t NC = p.in.coords.size() * size_t(p.in.channels);
  const auto gm = random_floats(NC, 21), gs = random_floats(NC, 22);
  const auto want = ref::backproject_backward(p.in, {gm.begin(), gm.end()}, {gs.begin(), gs.end()});
  const Gpu g = run_forward(ctx(), p, 2);
  const auto a = run_backward(ctx(), p, g, gm, gs);
  EXPECT_TRUE(ref::all_close(a, want, 2e-4, 1e-3));
  for (int r = 0; r < 3; ++r)
    EXPECT_EQ(run_backward(ctx(), p, g, gm, gs), a) << "run " << r << " differs bitwise";
}

TEST_F(Backproject, BackwardPartialQuadGroups) {
  // 21 channels: 6 quads (the last partial), grouped 4 + 2 per invocation; 24: the vec4 path, 4 + 2.
  for (const Config& c : {Config{7, 3, 9, 13, 21, 41, 1}, Config{8, 3, 7, 11, 24, 53, 2}}) {
    SCOPED_TRACE("seed " + std::to_string(c.seed));
    const Problem p = make_problem(c.seed, c.views, c.height, c.width, c.channels, c.voxels, c.stride);
    const size_t NC = p.in.coords.size() * size_t(c.channels);
    const auto gm = random_floats(NC, c.seed + 40), gs = random_floats(NC, c.seed + 41);
    const auto want = ref::backproject_backward(p.in, {gm.begin(), gm.end()}, {gs.begin(), gs.end()});
    const Gpu g = run_forward(ctx(), p, c.stride);
    EXPECT_TRUE(ref::all_close(run_backward(ctx(), p, g, gm, gs), want, 2e-4, 1e-3));
  }
}

TEST_F(Backproject, EpsilonBehaviour) {
  for (double eps : {1e-6, 1e-2}) {
    SCOPED_TRACE("eps " + std::to_string(eps));
    // Constant maps (per channel): every valid sample is equal, var = 0, std = sqrt(ε) and the std term
    // has no gradient (the clamp's flat side).
    Problem p = make_problem(5, 3, 7, 11, 5, 37, 1, eps);
    for (size_t i = 0; i < p.features.size(); ++i) p.features[i] = 0.25f * float(i % 5) - 0.4f;
    p.in.features.assign(p.features.begin(), p.features.end());
    const auto want = ref::backproject(p.in);
    const Gpu g = run_forward(ctx(), p);
    expect_forward_matches(p, g, want);
    const auto sd = g.out.std.download<float>();
    for (size_t n = 0; n < want.count.size(); ++n)
      for (size_t c = 0; c < 5; ++c)
        ASSERT_NEAR(sd[n * 5 + c], want.count[n] > 0 ? std::sqrt(eps) : 0.0,
                    2e-4 * std::sqrt(1e-6 / eps) + 1e-7);
    const size_t NC = p.in.coords.size() * 5;
    const std::vector<float> zeros(NC, 0.0f);
    const auto got = run_backward(ctx(), p, g, zeros, random_floats(NC, 31));
    double worst = 0;
    for (float x : got) worst = std::max(worst, double(std::abs(x)));
    EXPECT_LT(worst, 1e-3);

    // Nearly constant maps (variance ~1e-6, at or far below ε): the ε regime of the std and its gradient.
    Problem r = make_problem(6, 3, 7, 11, 5, 37, 1, eps);
    std::mt19937 rng(7);
    for (float& f : r.features) f = 0.5f + 1e-3f * std::uniform_real_distribution<float>(-1, 1)(rng);
    r.in.features.assign(r.features.begin(), r.features.end());
    const auto want_r = ref::backproject(r.in);
    const Gpu gr = run_forward(ctx(), r);
    expect_forward_matches(r, gr, want_r);
    const auto gs = random_floats(NC, 32);
    const auto want_grad =
        ref::backproject_backward(r.in, std::vector<double>(NC, 0.0), {gs.begin(), gs.end()});
    EXPECT_TRUE(ref::all_close(run_backward(ctx(), r, gr, zeros, gs), want_grad, 2e-3, 1e-2));
  }
}

// A validity box wider than the texel-centre span (the original image's frustum, image_frustum_box):
// voxels projecting into the band around the span count as seen and read the border texels; forward and
// backward match the reference, whose backward matches central differences.
TEST_F(Backproject, ValidBoxWidensTheViewsAndClampsToTheBorder) {
  for (const Config& c : {Config{11, 3, 7, 11, 5, 61, 1}, Config{12, 4, 9, 13, 8, 73, 1}}) {
    SCOPED_TRACE("seed " + std::to_string(c.seed));
    const std::array<double, 4> box{-0.45, -0.3, c.width - 1 + 0.8, c.height - 1 + 0.7};
    const Problem p = make_problem(c.seed, c.views, c.height, c.width, c.channels, c.voxels, 1, 1e-6, box);
    const auto want = ref::backproject(p.in);
    const Gpu g = run_forward(ctx(), p);
    expect_forward_matches(p, g, want);
    // The band matters: some voxel-views are valid only because of it (default-box reference).
    ref::BackprojectInput span = p.in;
    span.valid_box.reset();
    const auto narrow = ref::backproject(span);
    int widened = 0;
    for (size_t n = 0; n < want.count.size(); ++n) {
      ASSERT_GE(want.count[n], narrow.count[n]);
      widened += want.count[n] > narrow.count[n];
    }
    EXPECT_GT(widened, 2);

    const size_t NC = p.in.coords.size() * size_t(c.channels);
    const auto gm = random_floats(NC, c.seed + 50), gs = random_floats(NC, c.seed + 51);
    const std::vector<double> gmd(gm.begin(), gm.end()), gsd(gs.begin(), gs.end());
    const auto grad = ref::backproject_backward(p.in, gmd, gsd);
    ref::BackprojectInput q = p.in;
    const std::vector<double> fd = ref::central_difference_in_place(
        q.features, 1e-5, [&] { return ref::backproject_loss(q, gmd, gsd); });
    EXPECT_TRUE(ref::all_close(std::vector<float>(grad.begin(), grad.end()), fd, 1e-6, 1e-5));
    EXPECT_TRUE(ref::all_close(run_backward(ctx(), p, g, gm, gs), grad, 2e-4, 1e-3));
  }
}

TEST_F(Backproject, ImageFrustumBox) {
  // A 1/16 map of a 640x480 image: the image [-0.5, 639.5] x [-0.5, 479.5] in map pixels.
  const auto b = ops::image_frustum_box(40, 30, 640, 480);
  EXPECT_DOUBLE_EQ(b[0], -0.5 / 16);
  EXPECT_DOUBLE_EQ(b[1], -0.5 / 16);
  EXPECT_DOUBLE_EQ(b[2], 639.5 / 16);
  EXPECT_DOUBLE_EQ(b[3], 479.5 / 16);
  const auto same = ops::image_frustum_box(11, 7, 11, 7);  // a full-size map: half a pixel each side
  EXPECT_DOUBLE_EQ(same[0], -0.5);
  EXPECT_DOUBLE_EQ(same[3], 6.5);
  EXPECT_THROW(ops::image_frustum_box(40, 30, 20, 480), Error);
}

TEST_F(Backproject, EmptyLevelGivesEmptyOutputsAndZeroGradient) {
  const Problem p = make_problem(1, 3, 7, 11, 5, 1);
  ops::VoxelLevel empty{1, Tensor::empty(ctx(), {0, 4}, DType::i32, "no_coords")};
  const Tensor feat = Tensor::from(ctx(), {3, 7, 11, 5}, p.features, "features");
  Tensor grad = Tensor::empty(ctx(), feat.shape(), DType::f32, "grad");
  const Tensor none = Tensor::empty(ctx(), {0, 5}, DType::f32, "none");
  vk::Recorder rec(ctx());
  ops::fill(rec, grad, 7.0f);
  const ops::BackprojectResult out = ops::backproject(rec, p.in.grid, empty, feat, p.in.cameras);
  ops::backproject_backward(rec, p.in.grid, empty, feat, p.in.cameras, out, none, none, grad);
  rec.submit_and_wait();
  EXPECT_EQ(out.mean.shape(), (Shape{0, 5}));
  EXPECT_EQ(out.count.shape(), (Shape{0}));
  for (float g : grad.download<float>()) ASSERT_EQ(g, 0.0f);
}

// 400 voxels on the optical axis all land in one feature-map cell. On a device whose loop limit caps the
// per-cell sort (llvmpipe: 361), the 4 texels of that cell get NaN gradients, never a truncated sum; every
// other texel keeps its (zero) gradient.
TEST_F(Backproject, OverfullCellGivesNaNNotATruncatedGradient) {
  const int n = 400, hw = 8, c = 4;
  ops::FragmentGrid grid;
  grid.origin = {0, 0, 0.5};
  grid.voxel_size = 0.01;
  grid.dims = {1, 1, n};
  std::vector<int32_t> coords;
  for (int z = 0; z < n; ++z) coords.insert(coords.end(), {0, 0, z, 0});
  ops::VoxelLevel level{1, Tensor::from(ctx(), {n, 4}, coords, "axis")};
  ops::BackprojectView view;
  view.K = {1, 0, 3.5, 0, 1, 3.5, 0, 0, 1};  // the axis projects to (3.5, 3.5): cell (3, 3)
  view.world_to_camera = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  std::vector<float> f(size_t(hw * hw * c));
  for (size_t i = 0; i < f.size(); ++i) f[i] = float(i % 7) * 0.25f;
  const Tensor feat = Tensor::from(ctx(), {1, hw, hw, c}, f, "features");
  const Tensor gmean = Tensor::from(ctx(), {n, c}, std::vector<float>(size_t(n * c), 1.0f), "grad_mean");
  const Tensor gstd = Tensor::from(ctx(), {n, c}, std::vector<float>(size_t(n * c), 0.0f), "grad_std");
  Tensor grad = Tensor::empty(ctx(), feat.shape(), DType::f32, "grad");
  vk::Recorder rec(ctx());
  const ops::BackprojectResult out = ops::backproject(rec, grid, level, feat, {view});
  ops::backproject_backward(rec, grid, level, feat, {view}, out, gmean, gstd, grad);
  rec.submit_and_wait();
  const bool capped = uint32_t(n) > ops::max_entries_per_cell(ctx().caps());
  const std::vector<float> g = grad.download<float>();
  for (int y = 0; y < hw; ++y)
    for (int x = 0; x < hw; ++x)
      for (int ch = 0; ch < c; ++ch) {
        const float v = g[size_t((y * hw + x) * c + ch)];
        const bool touched = (x == 3 || x == 4) && (y == 3 || y == 4);
        if (!touched)
          ASSERT_EQ(v, 0.0f) << x << "," << y;
        else if (capped)
          ASSERT_TRUE(std::isnan(v)) << x << "," << y;
        else  // each of the 400 samples puts weight 1/4 on the texel, with dL/ds = 1/1 (one view)
          ASSERT_NEAR(v, 0.25f * n, 1e-2f) << x << "," << y;
      }
}

TEST_F(Backproject, RejectsBadArguments) {
  const Problem p = make_problem(1, 3, 7, 11, 5, 7);
  Gpu g = run_forward(ctx(), p);
  vk::Recorder rec(ctx());
  auto cams = p.in.cameras;
  cams.pop_back();
  EXPECT_THROW(ops::backproject(rec, p.in.grid, g.level, g.features, cams), Error);
  cams = p.in.cameras;
  cams[1].K[4] = std::nan("");
  EXPECT_THROW(ops::backproject(rec, p.in.grid, g.level, g.features, cams), Error);
  ops::BackprojectOptions bad;
  bad.std_epsilon = 0;
  EXPECT_THROW(ops::backproject(rec, p.in.grid, g.level, g.features, p.in.cameras, bad), Error);
  ops::BackprojectOptions narrow;  // a validity box must contain [0, W-1] x [0, H-1]
  narrow.valid_box = std::array<double, 4>{0, 0, 9.5, 6};
  EXPECT_THROW(ops::backproject(rec, p.in.grid, g.level, g.features, p.in.cameras, narrow), Error);
  Tensor thin = Tensor::empty(ctx(), {3, 1, 11, 5}, DType::f32, "thin");
  EXPECT_THROW(ops::backproject(rec, p.in.grid, g.level, thin, p.in.cameras), Error);
  Tensor wrong = Tensor::empty(ctx(), {7, 4}, DType::f32, "wrong");
  Tensor grad = Tensor::empty(ctx(), g.features.shape(), DType::f32, "grad");
  EXPECT_THROW(
      ops::backproject_backward(rec, p.in.grid, g.level, g.features, p.in.cameras, g.out, wrong, wrong, grad),
      Error);
}

}  // namespace
}  // namespace uniplane
