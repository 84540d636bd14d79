// SPVCNN's point branch (engine/ops/point_voxel.h) against the double reference
// (tests/reference/point_voxel.h): random point sets at stride 1 and 2 (a point outside the fragment, a
// negative one), coarse sets at 2s, 4s and 8s that miss corners and cells, points with no corner at
// all, empty sets. The map is compared exactly (rows, counts) and to 1e-6 (weights); features to
// 1e-5 + 1e-5 |want|. The tape wrappers against central differences are op-harness cases
// (tests/ops/point_voxel.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "engine/nn/rng.h"
#include "engine/ops/point_voxel.h"
#include "engine/ops/rows.h"
#include "tests/reference/compare.h"
#include "tests/reference/point_voxel.h"
#include "tests/reference/sparse_voxels.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using ref::Coord;
using test::random_floats;
using test::widen;

class PointVoxelTest : public test::VkTest {};

// Sorted unique cells of the level grid at `stride` kept with probability `density`, plus `extra`.
std::vector<Coord> random_set(std::mt19937& rng, const ops::FragmentGrid& grid, int stride, double density,
                              const std::vector<Coord>& extra = {}) {
  const auto d = ops::level_dims(grid, stride);
  std::bernoulli_distribution keep(density);
  std::vector<Coord> out = extra;
  for (int z = 0; z < d[2]; ++z)
    for (int y = 0; y < d[1]; ++y)
      for (int x = 0; x < d[0]; ++x)
        if (keep(rng)) out.push_back({stride * x, stride * y, stride * z, 0});
  return ref::sort_unique(out).unique;
}

ops::SparseVoxels upload(vk::Context& ctx, const std::vector<Coord>& set, int stride) {
  std::vector<int32_t> flat;
  for (const Coord& c : set) flat.insert(flat.end(), c.begin(), c.end());
  return {stride, Tensor::from(ctx, {int64_t(set.size()), 4}, flat, "coords"), {}};
}

struct Case {
  int s, S;
  std::array<int32_t, 3> dims;
  double point_density, coarse_density;
  int64_t channels;
};

// Runs every op on one case and compares with the reference; returns the reference map for the caller's
// coverage checks.
ref::RefPointVoxelMap check_case(vk::Context& ctx, const ops::FragmentGrid& grid,
                                 const std::vector<Coord>& points, int s, const std::vector<Coord>& coarse,
                                 int S, int64_t channels, uint32_t seed) {
  nn::Rng rng(seed);
  const auto want = ref::point_voxel_map(grid, points, s, coarse, S);
  const int64_t np = int64_t(points.size()), nv = int64_t(coarse.size());
  const auto xv = random_floats(rng, size_t(nv * channels)), gp = random_floats(rng, size_t(np * channels)),
             pf = random_floats(rng, size_t(np * channels)), gv = random_floats(rng, size_t(nv * channels));
  const Tensor voxel = Tensor::from(ctx, {nv, channels}, xv, "voxel"),
               grad_points = Tensor::from(ctx, {np, channels}, gp, "grad_points"),
               point_f = Tensor::from(ctx, {np, channels}, pf, "point_features"),
               grad_voxels = Tensor::from(ctx, {nv, channels}, gv, "grad_voxels");
  vk::Recorder rec(ctx);
  const ops::PointVoxelMap m =
      ops::point_voxel_map(rec, grid, upload(ctx, points, s), upload(ctx, coarse, S));
  const Tensor dev = ops::devoxelize(rec, m, voxel);
  const Tensor dev_b = ops::devoxelize_backward(rec, m, grad_points);
  const Tensor dev_b2 = ops::devoxelize_backward(rec, m, grad_points);
  const Tensor vox = ops::voxelize_mean(rec, m, point_f);
  const Tensor vox_b = ops::voxelize_mean_backward(rec, m, grad_voxels);
  rec.submit_and_wait();
  EXPECT_EQ(m.n_points, np);
  EXPECT_EQ(m.n_voxels, nv);
  EXPECT_EQ(m.corner_rows.download<int32_t>(), want.corner_rows);
  EXPECT_TRUE(ref::all_close(m.corner_weights.download<float>(), want.corner_weights, 1e-6, 0));
  EXPECT_EQ(m.cell_rows.download<int32_t>(), want.cell_rows);
  EXPECT_EQ(m.cell_counts.download<int32_t>(), want.cell_counts);
  // The transposed lists hold every corner with a weight (and every cell member, k = 0).
  uint32_t entries = 0;
  for (size_t e = 0; e < want.corner_rows.size(); ++e)
    entries += want.corner_rows[e] >= 0 && (e < size_t(np) || want.corner_weights[e] != 0);
  EXPECT_EQ(m.voxel_offsets.download<uint32_t>().back(), entries);
  EXPECT_TRUE(ref::all_close(dev.download<float>(), ref::devoxelize(want, widen(xv), channels), 1e-5, 1e-5));
  EXPECT_TRUE(ref::all_close(dev_b.download<float>(), ref::devoxelize_backward(want, widen(gp), channels),
                             1e-5, 1e-5));
  EXPECT_EQ(dev_b.download<float>(), dev_b2.download<float>()) << "the backward is not deterministic";
  EXPECT_TRUE(
      ref::all_close(vox.download<float>(), ref::voxelize_mean(want, widen(pf), channels), 1e-5, 1e-5));
  EXPECT_TRUE(ref::all_close(vox_b.download<float>(), ref::voxelize_mean_backward(want, widen(gv), channels),
                             1e-5, 1e-5));
  return want;
}

TEST_F(PointVoxelTest, RandomSetsMatchReference) {
  std::mt19937 rng(23);
  int with_partial_corners = 0, with_no_corner = 0, cell_absent_with_corners = 0, empty_voxels = 0;
  for (const Case& c : {Case{1, 2, {9, 7, 5}, 0.4, 0.6, 5}, Case{1, 4, {13, 10, 9}, 0.3, 0.5, 3},
                        Case{2, 4, {17, 12, 11}, 0.5, 0.7, 7}, Case{2, 8, {21, 18, 17}, 0.3, 0.6, 4},
                        Case{1, 1, {5, 4, 3}, 0.5, 0.5, 2}}) {
    SCOPED_TRACE("s " + std::to_string(c.s) + " S " + std::to_string(c.S));
    const ops::FragmentGrid grid{{0, 0, 0}, 0.04, c.dims};
    const auto pd = ops::level_dims(grid, c.s);
    // One point past the fragment's last cell and one negative: both dropped.
    const std::vector<Coord> outside{{c.s * pd[0], 0, 0, 0}, {-c.s, c.s, 0, 0}};
    const auto points = random_set(rng, grid, c.s, c.point_density, outside);
    const auto coarse = random_set(rng, grid, c.S, c.coarse_density);
    const auto want = check_case(ctx(), grid, points, c.s, coarse, c.S, c.channels, uint32_t(c.S * 7 + c.s));
    const int64_t n = want.n_points;
    for (int64_t i = 0; i < n; ++i) {
      int found = 0;
      for (int64_t k = 0; k < 8; ++k) found += want.corner_rows[size_t(k * n + i)] >= 0;
      with_partial_corners += found > 0 && found < 8;
      with_no_corner += found == 0;
      cell_absent_with_corners += found > 0 && want.cell_rows[size_t(i)] < 0;
    }
    for (int32_t count : want.cell_counts) empty_voxels += count == 0;
  }
  // The random sets must reach every case the brief names.
  EXPECT_GT(with_partial_corners, 0);
  EXPECT_GT(with_no_corner, 2);
  EXPECT_GT(cell_absent_with_corners, 0);
  EXPECT_GT(empty_voxels, 0);
}

TEST_F(PointVoxelTest, HandPickedWeights) {
  // Stride 1 points, S = 4: p = (1, 2, 3) in cell 0 with f = (1/4, 1/2, 3/4); the coarse set holds
  // corners 0 (0,0,0), 3 (4,4,0) and 7 (4,4,4) only, so w ∝ (3/4·1/2·1/4, 1/4·1/2·1/4, 1/4·1/2·3/4).
  // q = (4, 0, 0) sits on its own (absent) cell corner with f = 0: its only non-zero weight is missing,
  // so all are 0.
  const ops::FragmentGrid grid{{0, 0, 0}, 0.04, {9, 9, 9}};
  const std::vector<Coord> points = ref::sort_unique({{1, 2, 3, 0}, {4, 0, 0, 0}}).unique;
  const std::vector<Coord> coarse = ref::sort_unique({{0, 0, 0, 0}, {4, 4, 0, 0}, {4, 4, 4, 0}}).unique;
  const auto want = check_case(ctx(), grid, points, 1, coarse, 4, 3, 5);
  const double w0 = 3.0 / 32, w3 = 1.0 / 32, w7 = 3.0 / 32, sum = w0 + w3 + w7 + 1e-8;
  ASSERT_EQ(points[1], (Coord{1, 2, 3, 0}));  // sorted by z first
  EXPECT_NEAR(want.corner_weights[0 * 2 + 1], w0 / sum, 1e-12);
  EXPECT_NEAR(want.corner_weights[3 * 2 + 1], w3 / sum, 1e-12);
  EXPECT_NEAR(want.corner_weights[7 * 2 + 1], w7 / sum, 1e-12);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(want.corner_weights[size_t(k * 2)], 0.0);
}

TEST_F(PointVoxelTest, EmptySets) {
  std::mt19937 rng(3);
  const ops::FragmentGrid grid{{0, 0, 0}, 0.04, {7, 6, 5}};
  const auto points = random_set(rng, grid, 1, 0.5), coarse = random_set(rng, grid, 2, 0.5);
  check_case(ctx(), grid, {}, 1, coarse, 2, 3, 1);
  check_case(ctx(), grid, points, 1, {}, 2, 3, 2);
  check_case(ctx(), grid, {}, 1, {}, 2, 3, 3);
}

TEST_F(PointVoxelTest, RefusesBadStrides) {
  const ops::FragmentGrid grid{{0, 0, 0}, 0.04, {8, 8, 8}};
  const std::vector<Coord> one{{0, 0, 0, 0}};
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::point_voxel_map(rec, grid, upload(ctx(), one, 2), upload(ctx(), one, 3)), Error);
  // 8 · 32³ loop iterations per coarse voxel exceed llvmpipe's limit.
  if (ops::loop_iteration_limit(ctx().caps()) < 8 * 32 * 32 * 32) {
    EXPECT_THROW(ops::point_voxel_map(rec, grid, upload(ctx(), one, 1), upload(ctx(), one, 32)), Error);
  }
}

}  // namespace
}  // namespace uniplane
