// Sparse voxel sets (engine/ops/sparse_voxels.h) against the CPU reference (tests/reference/sparse_voxels.h):
// GPU radix sort + unique on random coordinates with duplicates, negative coordinates and batch indices
// (N = 0, 1, odd sizes), snapping to parents, the key range check, and the exact-key hash (table content
// equal to sequential ordered probing in any insertion order, lookups of members and non-members,
// collisions forced by a small table and by keys sharing one home slot), and the row gather.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>

#include "engine/ops/sparse_voxels.h"
#include "engine/tensor.h"
#include "tests/reference/sparse_voxels.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using ref::Coord;
using test::VkTest;

class SparseVoxelsTest : public VkTest {};

std::vector<int32_t> flatten(const std::vector<Coord>& c) {
  std::vector<int32_t> out;
  for (const Coord& x : c) out.insert(out.end(), x.begin(), x.end());
  return out;
}

std::vector<Coord> to_coords(const std::vector<int32_t>& flat) {
  std::vector<Coord> out(flat.size() / 4);
  for (size_t i = 0; i < out.size(); ++i)
    for (size_t a = 0; a < 4; ++a) out[i][a] = flat[4 * i + a];
  return out;
}

// n random coordinates in [lo, hi)^3 (multiples of stride) with batch in [0, batches): small boxes give
// many duplicates.
std::vector<Coord> random_coords(std::mt19937& rng, size_t n, int lo, int hi, int stride, int batches) {
  std::uniform_int_distribution<int> u(lo, hi - 1), b(0, batches - 1);
  std::vector<Coord> out(n);
  for (Coord& c : out) c = {stride * u(rng), stride * u(rng), stride * u(rng), b(rng)};
  return out;
}

Tensor upload(vk::Context& ctx, const std::vector<Coord>& c) {
  return Tensor::from(ctx, {int64_t(c.size()), 4}, flatten(c), "coords");
}

TEST_F(SparseVoxelsTest, SortUniqueMatchesReference) {
  std::mt19937 rng(11);
  struct Case {
    size_t n;
    int lo, hi, stride, batches;
  };
  for (const Case& c : {Case{1, 0, 4, 1, 1}, Case{2, 0, 1, 1, 1}, Case{37, -3, 3, 2, 1},
                        Case{1001, 0, 9, 1, 2}, Case{5003, -20, 20, 4, 3}, Case{777, -32768, 32768, 1, 1}}) {
    const auto coords = random_coords(rng, c.n, c.lo, c.hi, c.stride, c.batches);
    const auto got = ops::sort_unique(ctx(), upload(ctx(), coords), c.stride);
    const auto want = ref::sort_unique(coords);
    EXPECT_EQ(got.set.stride, c.stride);
    EXPECT_EQ(to_coords(got.set.coords.download<int32_t>()), want.unique) << "n " << c.n;
    EXPECT_EQ(got.inverse.download<int32_t>(), want.inverse) << "n " << c.n;
    EXPECT_EQ(got.first.download<int32_t>(), want.first) << "n " << c.n;
    EXPECT_LE(want.unique.size(), c.n);
  }
}

TEST_F(SparseVoxelsTest, SortOrderIsBatchThenZYX) {
  const std::vector<Coord> coords{{1, 0, 0, 1},  {0, 0, 1, 0}, {0, 1, 0, 0}, {1, 0, 0, 0},
                                  {-1, 0, 0, 0}, {0, 0, 1, 0}, {0, 0, -5, 1}};
  const auto got = ops::sort_unique(ctx(), upload(ctx(), coords), 1);
  const std::vector<Coord> want{{-1, 0, 0, 0}, {1, 0, 0, 0},  {0, 1, 0, 0},
                                {0, 0, 1, 0},  {0, 0, -5, 1}, {1, 0, 0, 1}};
  EXPECT_EQ(to_coords(got.set.coords.download<int32_t>()), want);
  EXPECT_EQ(got.inverse.download<int32_t>(), (std::vector<int32_t>{5, 3, 2, 1, 0, 3, 4}));
}

TEST_F(SparseVoxelsTest, SnapGivesParents) {
  std::mt19937 rng(12);
  const auto coords = random_coords(rng, 2049, -9, 9, 1, 1);
  const auto got = ops::sort_unique(ctx(), upload(ctx(), coords), 4, 4);
  const auto want = ref::sort_unique(coords, 4);
  EXPECT_EQ(to_coords(got.set.coords.download<int32_t>()), want.unique);
  EXPECT_EQ(got.inverse.download<int32_t>(), want.inverse);
  for (const Coord& c : want.unique)
    for (size_t a = 0; a < 3; ++a) ASSERT_EQ(((c[a] % 4) + 4) % 4, 0);
}

TEST_F(SparseVoxelsTest, MakeSetKeepsFirstRowFeatures) {
  std::mt19937 rng(16);
  const int64_t C = 5;
  for (size_t n : {size_t(1), size_t(213)}) {
    const auto coords = random_coords(rng, n, -3, 3, 2, 1);
    std::vector<float> feat(n * size_t(C));
    for (float& f : feat) f = std::uniform_real_distribution<float>(-1, 1)(rng);
    const auto set = ops::make_sparse_voxels(ctx(), upload(ctx(), coords),
                                             Tensor::from(ctx(), {int64_t(n), C}, feat, "features"), 2);
    const auto want = ref::sort_unique(coords);
    EXPECT_EQ(to_coords(set.coords.download<int32_t>()), want.unique);
    ASSERT_EQ(set.features.shape(), (Shape{int64_t(want.unique.size()), C}));
    std::vector<float> want_feat;
    for (int32_t r : want.first)
      want_feat.insert(want_feat.end(), feat.begin() + r * C, feat.begin() + (r + 1) * C);
    EXPECT_EQ(set.features.download<float>(), want_feat);  // a copy: exact
  }
  // Without features, and argument checks.
  EXPECT_FALSE(ops::make_sparse_voxels(ctx(), upload(ctx(), {{0, 0, 0, 0}}), Tensor(), 1).features.defined());
  EXPECT_THROW(ops::make_sparse_voxels(ctx(), upload(ctx(), {{0, 0, 0, 0}}), Tensor::empty(ctx(), {2, 3}), 1),
               Error);
}

// gather_rows is a copy, compared exactly: rgba32f (C = 8), rg32f (C = 6) and r32f (C = 5) texels,
// repeated and reversed rows, a source view at a non-zero row offset.
TEST_F(SparseVoxelsTest, GatherRowsCopiesRows) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int64_t c : {8, 6, 5}) {
    SCOPED_TRACE("C = " + std::to_string(c));
    const int64_t n = 23, first = 16, m = 31;  // 16 rows: the view stays texel-aligned for any C
    std::vector<float> src(size_t((n + first) * c));
    for (float& v : src) v = u(rng);
    std::vector<int32_t> rows(static_cast<size_t>(m));
    for (int64_t i = 0; i < m; ++i) rows[size_t(i)] = int32_t((7 * i + 3) % n);
    rows[0] = rows[1] = int32_t(n - 1);
    const Tensor all = Tensor::from(ctx(), {n + first, c}, src);
    const Tensor r = Tensor::from(ctx(), {m}, rows);
    vk::Recorder rec(ctx());
    const Tensor out = ops::gather_rows(rec, all.slice(first, first + n), r);
    rec.submit_and_wait();
    const std::vector<float> got = out.download<float>();
    ASSERT_EQ(got.size(), size_t(m * c));
    for (int64_t i = 0; i < m; ++i)
      for (int64_t k = 0; k < c; ++k)
        EXPECT_EQ(got[size_t(i * c + k)], src[size_t((first + rows[size_t(i)]) * c + k)]) << i << ", " << k;
  }
}

TEST_F(SparseVoxelsTest, ChildrenOfKeptVoxelsBecomeASet) {
  // select -> split_children -> repeat_children (volume.h) -> a sorted set whose features are the parents'.
  std::mt19937 rng(17);
  std::vector<Coord> kept;
  std::uniform_int_distribution<int32_t> u(0, 23);
  for (int i = 0; i < 29; ++i) kept.push_back({4 * u(rng), 4 * u(rng), 4 * u(rng), 0});
  kept = ref::sort_unique(kept).unique;
  const int64_t m = int64_t(kept.size()), C = 3;
  std::vector<float> feat(size_t(m * C));
  for (float& f : feat) f = std::uniform_real_distribution<float>(-1, 1)(rng);
  vk::Recorder rec(ctx());
  const ops::VoxelLevel children = ops::split_children(rec, ops::VoxelLevel{4, upload(ctx(), kept)});
  const Tensor child_feat = Tensor::empty(ctx(), {8 * m, C});
  ops::repeat_children(rec, Tensor::from(ctx(), {m, C}, feat, "parent"), child_feat);
  rec.submit_and_wait();
  const auto set = ops::make_sparse_voxels(ctx(), children.coords, child_feat, children.stride);
  const auto want_children = ref::split_children(kept, 4);
  const auto want = ref::sort_unique(want_children);
  ASSERT_EQ(want.unique.size(), want_children.size());  // children of unique parents are unique
  EXPECT_EQ(to_coords(set.coords.download<int32_t>()), want.unique);
  const auto got = set.features.download<float>();
  for (size_t r = 0; r < want.unique.size(); ++r) {
    const size_t parent = size_t(want.first[r]) / 8;
    for (int64_t c = 0; c < C; ++c)
      ASSERT_EQ(got[r * size_t(C) + size_t(c)], feat[parent * size_t(C) + size_t(c)]);
  }
}

TEST_F(SparseVoxelsTest, EmptySet) {
  const auto got = ops::sort_unique(ctx(), Tensor::empty(ctx(), {0, 4}, DType::i32), 2);
  EXPECT_EQ(got.set.size(), 0);
  EXPECT_EQ(got.inverse.numel(), 0);
  EXPECT_EQ(got.first.numel(), 0);
  vk::Recorder rec(ctx());
  const auto h = ops::build_voxel_hash(rec, got.set);
  const Tensor rows = ops::lookup_voxels(rec, h, upload(ctx(), {{0, 0, 0, 0}, {2, 2, 2, 0}}));
  rec.submit_and_wait();
  EXPECT_EQ(h.capacity, 16u);
  EXPECT_EQ(rows.download<int32_t>(), (std::vector<int32_t>{-1, -1}));
  EXPECT_EQ(h.rows.download<int32_t>(), std::vector<int32_t>(16, -1));
}

TEST_F(SparseVoxelsTest, OutOfKeyRangeIsRefused) {
  for (const Coord& bad :
       {Coord{32768, 0, 0, 0}, Coord{0, -32769, 0, 0}, Coord{0, 0, 0, -1}, Coord{0, 0, 0, 65536}}) {
    try {
      ops::sort_unique(ctx(), upload(ctx(), {{0, 0, 0, 0}, bad, {1, 1, 1, 0}}), 1);
      ADD_FAILURE() << "accepted an out-of-range coordinate";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("outside the exact key range"), std::string::npos) << e.what();
    }
  }
  try {
    ops::sort_unique(ctx(), upload(ctx(), {{0, 0, 0, 0}, {-2, 4, 6, 0}, {2, 3, 0, 0}}), 2);
    ADD_FAILURE() << "accepted a coordinate off the stride";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a multiple of the level stride 2"), std::string::npos)
        << e.what();
  }
  // Snapped to parents at stride 4 every coordinate is a multiple of 4; -2 snaps to -4, not 0.
  const auto parents = ops::sort_unique(ctx(), upload(ctx(), {{-2, 4, 6, 0}, {2, 3, 0, 0}}), 4, 4);
  EXPECT_EQ(to_coords(parents.set.coords.download<int32_t>()),
            (std::vector<Coord>{{0, 0, 0, 0}, {-4, 4, 4, 0}}));
  EXPECT_THROW(ops::sort_unique(ctx(), Tensor::empty(ctx(), {3, 3}, DType::i32), 1), Error);
  EXPECT_THROW(ops::sort_unique(ctx(), Tensor::empty(ctx(), {3, 4}, DType::f32), 1), Error);
}

// The GPU table equals sequential ordered probing; every member is found at its row, every non-member
// (a neighbour not in the set) gives -1.
void check_hash(vk::Context& ctx, const std::vector<Coord>& set, int64_t capacity, std::mt19937& rng) {
  ops::SparseVoxels s{1, upload(ctx, set), {}};
  vk::Recorder rec(ctx);
  const auto h = ops::build_voxel_hash(rec, s, capacity);
  std::vector<Coord> queries = set;
  for (const Coord& c : set) queries.push_back({c[0] + 1, c[1], c[2] - 1, c[3]});
  queries.push_back({0, 0, 0, 7});
  const Tensor rows = ops::lookup_voxels(rec, h, upload(ctx, queries));
  rec.submit_and_wait();
  std::vector<int32_t> order(set.size());
  std::iota(order.begin(), order.end(), 0);
  const auto forward = ref::voxel_hash(set, h.capacity, order);
  std::shuffle(order.begin(), order.end(), rng);
  EXPECT_EQ(ref::voxel_hash(set, h.capacity, order), forward) << "reference not order-independent";
  EXPECT_EQ(h.rows.download<int32_t>(), forward) << "capacity " << h.capacity;
  const auto keys = h.keys.download<uint32_t>();
  for (size_t slot = 0; slot < forward.size(); ++slot) {
    const int32_t r = forward[slot];
    const uint64_t want = r < 0 ? ~uint64_t(0)
                                : ops::pack_voxel_key(set[size_t(r)][0], set[size_t(r)][1], set[size_t(r)][2],
                                                      set[size_t(r)][3]);
    ASSERT_EQ(keys[2 * slot] | (uint64_t(keys[2 * slot + 1]) << 32), want) << "slot " << slot;
  }
  std::map<Coord, int32_t> row;
  for (size_t i = 0; i < set.size(); ++i) row[set[i]] = int32_t(i);
  const auto got = rows.download<int32_t>();
  for (size_t q = 0; q < queries.size(); ++q) {
    const auto it = row.find(queries[q]);
    ASSERT_EQ(got[q], it == row.end() ? -1 : it->second) << "query " << q;
  }
}

TEST_F(SparseVoxelsTest, HashMatchesOrderedProbing) {
  std::mt19937 rng(13);
  for (size_t n : {size_t(1), size_t(15), size_t(100), size_t(3001)}) {
    const auto set = ref::sort_unique(random_coords(rng, n, -40, 40, 1, 2)).unique;
    check_hash(ctx(), set, 0, rng);  // default capacity >= 2N
    int64_t small = 1;
    while (small <= int64_t(set.size())) small <<= 1;
    check_hash(ctx(), set, small, rng);  // load up to ~1: long probe runs, wrap-around
  }
}

TEST_F(SparseVoxelsTest, HashKeysSharingOneHomeSlot) {
  // 13 coordinates whose keys all hash to slot 5 of a 16-slot table, plus 2 others.
  std::vector<Coord> set;
  for (int32_t x = 0; set.size() < 13; ++x)
    if ((ops::voxel_slot_hash(ops::pack_voxel_key(x, 3, -2, 0)) & 15u) == 5u) set.push_back({x, 3, -2, 0});
  set.push_back({-7, 1, 1, 0});
  set.push_back({9, 9, 9, 1});
  set = ref::sort_unique(set).unique;
  std::mt19937 rng(14);
  check_hash(ctx(), set, 16, rng);
  check_hash(ctx(), set, 0, rng);
}

TEST_F(SparseVoxelsTest, HashOfTheLargestKey) {
  // (32767, 32767, 32767, 65535) packs to all ones, the empty slots' key: found when present, -1 when not.
  const Coord top{32767, 32767, 32767, 65535};
  std::mt19937 rng(15);
  check_hash(ctx(), {{0, 0, 0, 0}, {5, -3, 2, 9}, top}, 0, rng);
  check_hash(ctx(), {{0, 0, 0, 0}, top}, 4, rng);
  ops::SparseVoxels s{1, upload(ctx(), {{0, 0, 0, 0}, {1, 1, 1, 0}}), {}};
  vk::Recorder rec(ctx());
  const auto h = ops::build_voxel_hash(rec, s, 4);
  const Tensor rows = ops::lookup_voxels(rec, h, upload(ctx(), {top, {1, 1, 1, 0}}));
  rec.submit_and_wait();
  EXPECT_EQ(rows.download<int32_t>(), (std::vector<int32_t>{-1, 1}));
}

TEST_F(SparseVoxelsTest, HashArguments) {
  ops::SparseVoxels s{1, upload(ctx(), {{0, 0, 0, 0}, {1, 0, 0, 0}}), {}};
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::build_voxel_hash(rec, s, 2), Error);   // not > N
  EXPECT_THROW(ops::build_voxel_hash(rec, s, 12), Error);  // not a power of two
  EXPECT_EQ(ops::voxel_hash_capacity(9), 32u);
  EXPECT_EQ(ops::voxel_hash_capacity(8), 16u);
}

}  // namespace
}  // namespace uniplane
