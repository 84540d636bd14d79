// TSDF integration on the GPU against the double-precision reference (tests/reference/tsdf.h) on random
// small volumes, cameras and depth maps with odd sizes; the slab split; the weight cap; colour; the
// per-level occupancy helper of issue 6; argument checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "engine/ops/tsdf.h"
#include "engine/ops/tsdf_occupancy.h"
#include "engine/tensor.h"
#include "tests/reference/tsdf.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::VkTest;

class Tsdf : public VkTest {};

// Camera-to-world pose at `eye` looking at `target` (OpenCV axes: x right, y down, z forward), with
// world +z as a rough "up" so the image is upright.
ops::TsdfView look_at(const std::array<double, 3>& eye, const std::array<double, 3>& target, double f,
                      int width, int height) {
  auto sub = [](auto a, auto b) { return std::array<double, 3>{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  auto norm = [](std::array<double, 3> a) {
    const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    return std::array<double, 3>{a[0] / n, a[1] / n, a[2] / n};
  };
  auto cross = [](auto a, auto b) {
    return std::array<double, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                                 a[0] * b[1] - a[1] * b[0]};
  };
  const auto z = norm(sub(target, eye));
  const auto x = norm(cross(z, std::array<double, 3>{0, 0, 1}));
  const auto y = cross(z, x);
  ops::TsdfView v;
  v.K = {f, 0, (width - 1) / 2.0 + 0.37, 0, f * 1.03, (height - 1) / 2.0 - 0.21, 0, 0, 1};
  for (int r = 0; r < 3; ++r) {
    v.camera_to_world[size_t(r * 4 + 0)] = x[size_t(r)];
    v.camera_to_world[size_t(r * 4 + 1)] = y[size_t(r)];
    v.camera_to_world[size_t(r * 4 + 2)] = z[size_t(r)];
    v.camera_to_world[size_t(r * 4 + 3)] = eye[size_t(r)];
  }
  v.camera_to_world[15] = 1;
  return v;
}

struct Frame {
  int width, height;
  std::vector<float> depth;
  std::vector<uint32_t> color;
  ops::TsdfView view;
};

// A camera on a sphere around the volume centre and a bumpy depth map near the centre's distance
// (so the truncation band crosses the volume), with ~5% missing pixels.
Frame random_frame(std::mt19937& rng, const ops::TsdfGrid& g, int width, int height) {
  std::uniform_real_distribution<double> u(0, 1);
  const std::array<double, 3> centre{g.origin[0] + 0.5 * (g.dims[0] - 1) * g.voxel_size,
                                     g.origin[1] + 0.5 * (g.dims[1] - 1) * g.voxel_size,
                                     g.origin[2] + 0.5 * (g.dims[2] - 1) * g.voxel_size};
  const double radius = 2.0 * g.voxel_size * double(std::max({g.dims[0], g.dims[1], g.dims[2]}));
  const double az = 2 * M_PI * u(rng), el = 0.8 * (u(rng) - 0.5);
  const std::array<double, 3> eye{centre[0] + radius * std::cos(el) * std::cos(az),
                                  centre[1] + radius * std::cos(el) * std::sin(az),
                                  centre[2] + radius * std::sin(el)};
  Frame f;
  f.width = width;
  f.height = height;
  f.view = look_at(eye, centre, 0.9 * width, width, height);
  f.depth.resize(size_t(width) * size_t(height));
  f.color.resize(f.depth.size());
  const double a = u(rng) * 0.3 * radius, ph = 6 * u(rng);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const size_t i = size_t(y) * size_t(width) + size_t(x);
      const double bump = a * std::sin(0.3 * x + ph) * std::cos(0.23 * y);
      f.depth[i] = u(rng) < 0.05 ? 0.0f : float(radius + bump + 0.01 * (u(rng) - 0.5));
      f.color[i] = uint32_t(rng() & 0xFFFFFFu);
    }
  return f;
}

struct Config {
  std::array<int64_t, 3> dims;
  int width, height;
  double voxel, trunc;
  bool color;
  unsigned seed;
  double behind = 0;  // TsdfOptions::behind_truncation
  bool dropoff = false;
};

// Largest per-channel difference of two packed colours.
int color_diff(uint32_t a, uint32_t b) {
  int worst = 0;
  for (int s = 0; s < 24; s += 8)
    worst = std::max(worst, std::abs(int((a >> s) & 255u) - int((b >> s) & 255u)));
  return worst;
}

TEST_F(Tsdf, MatchesReferenceOnRandomVolumes) {
  size_t total_compared = 0, total_updated = 0;
  for (const Config& c :
       {Config{{13, 11, 9}, 37, 29, 0.05, 0.12, false, 1}, Config{{7, 19, 15}, 41, 23, 0.03, 0.05, true, 2},
        Config{{21, 5, 17}, 19, 31, 0.08, 0.3, true, 3},
        // Behind-surface rules: a shorter cut, with and without the weight dropoff, with colour.
        Config{{15, 9, 11}, 33, 27, 0.04, 0.16, true, 4, 0.07, true},
        Config{{9, 13, 7}, 29, 35, 0.05, 0.2, false, 5, 0.09, false},
        Config{{11, 7, 13}, 23, 21, 0.06, 0.24, false, 6, 0, true}}) {
    SCOPED_TRACE("seed " + std::to_string(c.seed));
    std::mt19937 rng(c.seed);
    ops::TsdfGrid g{{-0.31, 0.17, 1.05}, c.voxel, c.dims};
    ops::TsdfOptions opt;
    opt.truncation = c.trunc;
    opt.color = c.color;
    opt.behind_truncation = c.behind;
    opt.behind_dropoff = c.dropoff;
    ops::TsdfVolume vol(ctx(), g, opt);
    ref::TsdfReference ref(g, opt);
    vk::Recorder rec(ctx());
    vol.reset(rec);
    for (int f = 0; f < 4; ++f) {
      const Frame fr = random_frame(rng, g, c.width, c.height);
      Tensor depth = Tensor::from(ctx(), {fr.height, fr.width}, fr.depth, "depth");
      Tensor color;
      if (c.color) color = Tensor::from(ctx(), {fr.height, fr.width}, fr.color, "color");
      vol.integrate(rec, depth, fr.view, color);
      ref.integrate(fr.depth, fr.width, fr.height, fr.view, c.color ? fr.color : std::vector<uint32_t>{},
                    1e-4);
    }
    rec.submit_and_wait();
    const ops::TsdfHostVolume got = vol.download();
    ASSERT_EQ(got.tsdf.size(), size_t(g.voxel_count()));
    size_t compared = 0, ambiguous = 0, band = 0, updated = 0, fractional = 0, behind = 0;
    double max_err = 0;
    for (size_t v = 0; v < got.tsdf.size(); ++v) {
      if (ref.ambiguous[v]) {
        ++ambiguous;
        continue;
      }
      ++compared;
      if (c.dropoff) {
        // Fractional weights: float sums of 1 + sdf / trunc, ~1e-6 each; colour averages of fractional
        // weights may round the other way at a half (one step).
        ASSERT_NEAR(double(got.weight[v]), ref.weight[v], 1e-4) << "voxel " << v;
        if (c.color) {
          ASSERT_LE(color_diff(got.color[v], ref.color[v]), 1) << "voxel " << v;
        }
        fractional += ref.weight[v] != std::floor(ref.weight[v]);
      } else {
        ASSERT_EQ(double(got.weight[v]), ref.weight[v]) << "voxel " << v;
        if (c.color) {
          ASSERT_EQ(got.color[v], ref.color[v]) << "voxel " << v;
        }
      }
      max_err = std::max(max_err, std::abs(double(got.tsdf[v]) - ref.tsdf[v]));
      behind += ref.weight[v] > 0 && ref.tsdf[v] < 0;
      if (ref.weight[v] > 0) ++updated;
      if (ref.weight[v] > 0 && std::abs(ref.tsdf[v]) < 1) ++band;
    }
    // Float vs double: sdf = depth − z carries ~1e-6 m of rounding, divided by trunc >= 0.05.
    EXPECT_LT(max_err, 1e-4);
    EXPECT_LT(double(ambiguous), 0.01 * double(got.tsdf.size()));
    // The test must exercise the interesting cases: voxels updated, inside the band and skipped.
    EXPECT_GT(band, compared / 20);
    EXPECT_GT(behind, compared / 100);  // the behind-surface side is exercised
    if (c.dropoff) {
      EXPECT_GT(fractional, compared / 100);
    }
    total_compared += compared;
    total_updated += updated;
  }
  EXPECT_LT(total_updated, total_compared);  // some voxels were skipped (behind the surface, outside views)
}

TEST_F(Tsdf, SlabSplitIsBitwiseIdentical) {
  std::mt19937 rng(11);
  ops::TsdfGrid g{{0.0, 0.0, 0.0}, 0.04, {17, 13, 23}};
  std::vector<Frame> frames;
  for (int f = 0; f < 3; ++f) frames.push_back(random_frame(rng, g, 33, 27));
  auto run = [&](int64_t max_slab) {
    ops::TsdfOptions opt;
    opt.truncation = 0.1;
    opt.color = true;
    opt.max_slab_voxels = max_slab;
    ops::TsdfVolume vol(ctx(), g, opt);
    vk::Recorder rec(ctx());
    vol.reset(rec);
    for (const Frame& fr : frames)
      vol.integrate(rec, Tensor::from(ctx(), {fr.height, fr.width}, fr.depth, "d"), fr.view,
                    Tensor::from(ctx(), {fr.height, fr.width}, fr.color, "c"));
    rec.submit_and_wait();
    return std::make_pair(vol.slab_count(), vol.download());
  };
  const auto [n1, whole] = run(0);
  const auto [n2, split] = run(17 * 13 * 5 + 7);  // 5 layers per slab: 5 slabs, the last with 3 layers
  EXPECT_EQ(n1, 1);
  EXPECT_EQ(n2, 5);
  EXPECT_EQ(whole.tsdf, split.tsdf);
  EXPECT_EQ(whole.weight, split.weight);
  EXPECT_EQ(whole.color, split.color);
  // And repeated runs are deterministic.
  const auto [n3, again] = run(0);
  EXPECT_EQ(whole.tsdf, again.tsdf);
}

TEST_F(Tsdf, WeightCapAndReference) {
  std::mt19937 rng(5);
  ops::TsdfGrid g{{0.1, -0.2, 0.3}, 0.05, {9, 11, 7}};
  ops::TsdfOptions opt;
  opt.truncation = 0.2;
  opt.max_weight = 2.5f;
  ops::TsdfVolume vol(ctx(), g, opt);
  ref::TsdfReference ref(g, opt);
  vk::Recorder rec(ctx());
  vol.reset(rec);
  const Frame fr = random_frame(rng, g, 25, 21);
  Tensor depth = Tensor::from(ctx(), {fr.height, fr.width}, fr.depth, "depth");
  for (int i = 0; i < 4; ++i) {  // the same view four times: weights 1, 2, 2.5, 2.5
    vol.integrate(rec, depth, fr.view);
    ref.integrate(fr.depth, fr.width, fr.height, fr.view);
  }
  rec.submit_and_wait();
  const auto got = vol.download();
  size_t capped = 0;
  for (size_t v = 0; v < got.tsdf.size(); ++v) {
    if (ref.ambiguous[v]) continue;
    ASSERT_EQ(double(got.weight[v]), ref.weight[v]);
    ASSERT_NEAR(got.tsdf[v], ref.tsdf[v], 1e-4);
    ASSERT_LE(got.weight[v], 2.5f);
    capped += got.weight[v] == 2.5f;
  }
  EXPECT_GT(capped, 10u);
}

TEST_F(Tsdf, RejectsBadArguments) {
  ops::TsdfGrid g{{0, 0, 0}, 0.05, {4, 4, 4}};
  ops::TsdfVolume vol(ctx(), g, {});
  vk::Recorder rec(ctx());
  const Frame fr = [] {
    std::mt19937 rng(1);
    return random_frame(rng, ops::TsdfGrid{{0, 0, 0}, 0.05, {4, 4, 4}}, 9, 7);
  }();
  Tensor depth = Tensor::from(ctx(), {7, 9}, fr.depth, "depth");
  Tensor color = Tensor::from(ctx(), {7, 9}, fr.color, "color");
  EXPECT_THROW(vol.integrate(rec, depth, fr.view, color), Error);  // colour given to a depth-only volume
  Tensor flat = Tensor::from(ctx(), {63}, fr.depth, "flat");
  EXPECT_THROW(vol.integrate(rec, flat, fr.view), Error);
  ops::TsdfView bad = fr.view;
  bad.K[0] = -1;
  EXPECT_THROW(vol.integrate(rec, depth, bad), Error);
  bad = fr.view;
  bad.camera_to_world[3] = NAN;
  EXPECT_THROW(vol.integrate(rec, depth, bad), Error);
  ops::TsdfOptions behind_too_far;
  behind_too_far.behind_truncation = behind_too_far.truncation * 1.5;
  EXPECT_THROW(ops::TsdfVolume(ctx(), g, behind_too_far), Error);
  ops::TsdfOptions tiny;
  tiny.max_slab_voxels = 15;  // less than one 4x4 layer
  EXPECT_THROW(ops::TsdfVolume(ctx(), g, tiny), Error);
  EXPECT_THROW(ops::TsdfVolume(ctx(), ops::TsdfGrid{{0, 0, 0}, 0.0, {4, 4, 4}}, {}), Error);
  ops::TsdfOptions with_color;
  with_color.color = true;
  ops::TsdfVolume cvol(ctx(), g, with_color);
  EXPECT_THROW(cvol.integrate(rec, depth, fr.view), Error);  // colour volume without colour
}

TEST_F(Tsdf, OccupancyLevelsMatchReference) {
  std::mt19937 rng(21);
  ops::OccupancyOptions opt;
  opt.nest_finer_levels = false;  // each level its own TSDF on the corner grid (PlanarRecon)
  opt.centre_samples = false;
  opt.origin = {-0.2, 0.1, 0.4};
  opt.finest_voxel_size = 0.04;
  opt.finest_dims = {23, 17, 21};  // odd: the coarser levels round up
  std::vector<ops::DepthFrame> frames;
  const ops::TsdfGrid g0{opt.origin, opt.finest_voxel_size, opt.finest_dims};
  for (int f = 0; f < 3; ++f) {
    const Frame fr = random_frame(rng, g0, 31, 25);
    frames.push_back({fr.width, fr.height, fr.depth, fr.view});
  }
  const auto levels = ops::fuse_occupancy_levels(ctx(), frames, opt);
  ASSERT_EQ(levels.size(), 3u);
  for (const auto& level : levels) {
    SCOPED_TRACE("stride " + std::to_string(level.stride));
    ops::TsdfGrid g{opt.origin,
                    opt.finest_voxel_size * level.stride,
                    {(23 + level.stride - 1) / level.stride, (17 + level.stride - 1) / level.stride,
                     (21 + level.stride - 1) / level.stride}};
    EXPECT_EQ(level.dims, g.dims);
    ops::TsdfOptions topt;
    topt.truncation = 3 * g.voxel_size;
    ref::TsdfReference ref(g, topt);
    for (const auto& f : frames) ref.integrate(f.depth, f.width, f.height, f.view);
    std::vector<std::array<int32_t, 3>> want;
    size_t ambiguous_occupied = 0;
    for (int64_t k = 0; k < g.dims[2]; ++k)
      for (int64_t j = 0; j < g.dims[1]; ++j)
        for (int64_t i = 0; i < g.dims[0]; ++i) {
          const size_t v = size_t((k * g.dims[1] + j) * g.dims[0] + i);
          if (ref.ambiguous[v]) {
            ++ambiguous_occupied;
            continue;
          }
          if (std::abs(ref.tsdf[v]) < 1 && ref.weight[v] > 1)
            want.push_back({int32_t(i) * level.stride, int32_t(j) * level.stride, int32_t(k) * level.stride});
        }
    // Compare on unambiguous voxels: every wanted voxel is present, and the rest are ambiguous ones.
    std::vector<std::array<int32_t, 3>> got;
    for (const auto& c : level.coords) {
      for (int32_t x : c) EXPECT_EQ(x % level.stride, 0);
      const int64_t i = c[0] / level.stride, j = c[1] / level.stride, k = c[2] / level.stride;
      if (!ref.ambiguous[size_t((k * g.dims[1] + j) * g.dims[0] + i)]) got.push_back(c);
    }
    EXPECT_EQ(got, want);
    EXPECT_GT(want.size(), 10u);
    EXPECT_LT(ambiguous_occupied, size_t(g.voxel_count() / 50 + 2));
  }
}

}  // namespace
}  // namespace uniplane

namespace uniplane {
namespace {

// nest_finer_levels: every coarser level is its own occupancy plus the cells of the finer level's
// occupied voxels, exactly; centre_samples: each level is fused on a grid shifted by (stride − 1) / 2
// finest voxels (checked against the reference on that grid).
TEST_F(Tsdf, OccupancyNestingAndCentreSamples) {
  std::mt19937 rng(23);
  ops::OccupancyOptions opt;
  opt.nest_finer_levels = false;  // PlanarRecon's conventions first, then each option on its own
  opt.centre_samples = false;
  opt.origin = {-0.2, 0.1, 0.4};
  opt.finest_dims = {23, 17, 21};
  const ops::TsdfGrid g0{opt.origin, opt.finest_voxel_size, opt.finest_dims};
  std::vector<ops::DepthFrame> frames;
  for (int f = 0; f < 3; ++f) {
    const Frame fr = random_frame(rng, g0, 31, 25);
    frames.push_back({fr.width, fr.height, fr.depth, fr.view});
  }
  using C = std::array<int32_t, 3>;
  const auto own = ops::fuse_occupancy_levels(ctx(), frames, opt);
  opt.nest_finer_levels = true;
  const auto nested = ops::fuse_occupancy_levels(ctx(), frames, opt);
  ASSERT_EQ(nested.size(), 3u);
  EXPECT_EQ(nested[0].coords, own[0].coords);  // the finest level is unchanged
  size_t added = 0;
  for (size_t l = 1; l < 3; ++l) {
    const int s = nested[l].stride;
    std::set<C> want(own[l].coords.begin(), own[l].coords.end());
    for (const C& c : nested[l - 1].coords) want.insert({c[0] / s * s, c[1] / s * s, c[2] / s * s});
    added += want.size() - own[l].coords.size();
    EXPECT_EQ(std::set<C>(nested[l].coords.begin(), nested[l].coords.end()), want) << "stride " << s;
    EXPECT_TRUE(std::is_sorted(nested[l].coords.begin(), nested[l].coords.end(), [](const C& a, const C& b) {
      return std::tie(a[2], a[1], a[0]) < std::tie(b[2], b[1], b[0]);
    }));
  }
  EXPECT_GT(added, 0u);  // the random frames leave finer voxels whose coarse corner is not occupied

  opt.nest_finer_levels = false;
  opt.centre_samples = true;
  const auto centred = ops::fuse_occupancy_levels(ctx(), frames, opt);
  for (const auto& level : centred) {
    SCOPED_TRACE("stride " + std::to_string(level.stride));
    ops::TsdfGrid g{opt.origin, opt.finest_voxel_size * level.stride, level.dims};
    for (double& o : g.origin) o += 0.5 * (level.stride - 1) * opt.finest_voxel_size;
    ops::TsdfOptions topt;
    topt.truncation = 3 * g.voxel_size;
    ref::TsdfReference ref(g, topt);
    for (const auto& f : frames) ref.integrate(f.depth, f.width, f.height, f.view);
    std::set<C> got(level.coords.begin(), level.coords.end());
    size_t checked = 0;
    for (int64_t k = 0; k < g.dims[2]; ++k)
      for (int64_t j = 0; j < g.dims[1]; ++j)
        for (int64_t i = 0; i < g.dims[0]; ++i) {
          const size_t v = size_t((k * g.dims[1] + j) * g.dims[0] + i);
          if (ref.ambiguous[v]) continue;
          const bool want = std::abs(ref.tsdf[v]) < 1 && ref.weight[v] > 1;
          const C c{int32_t(i) * level.stride, int32_t(j) * level.stride, int32_t(k) * level.stride};
          ASSERT_EQ(got.count(c) == 1, want) << i << " " << j << " " << k;
          checked += want;
        }
    EXPECT_GT(checked, 10u);
  }
}

}  // namespace
}  // namespace uniplane
