// ops::cell_binning (engine/ops/cell_binning.h) against its reference (tests/reference/cell_binning.h) on
// fixed seeds and odd sizes: one cell, one entry, more cells than entries, crowded cells (up to the
// device's per-cell limit), a third of the entries not binned; exact (integers). Repeated runs give the
// same list (the scatter's slots depend on scheduling, the sort restores the order). The limits and bad
// arguments are refused with the op's name.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/nn/rng.h"
#include "engine/ops/cell_binning.h"
#include "engine/tensor.h"
#include "engine/util/error.h"
#include "engine/vk/recorder.h"
#include "tests/reference/cell_binning.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

class CellBinning : public test::VkTest {};

std::vector<int32_t> random_cells(nn::Rng& rng, int64_t entries, int64_t cells, int64_t crowd) {
  std::vector<int32_t> cell(static_cast<size_t>(entries));
  for (auto& c : cell) {
    const double u = rng.uniform(0, 1);
    // A third not binned; with a crowd, a quarter in cell 0.
    c = u < 1.0 / 3 ? -1 : crowd > 0 && u < 7.0 / 12 ? 0 : int32_t(rng.uniform(0, double(cells)));
    c = std::min<int32_t>(c, int32_t(cells - 1));
  }
  return cell;
}

struct Got {
  std::vector<uint32_t> offsets, list;
};

Got run(vk::Context& ctx, const std::vector<int32_t>& entry_cell, const std::vector<uint32_t>& counts) {
  const Tensor cell = Tensor::from(ctx, {int64_t(entry_cell.size())}, entry_cell, "entry_cell");
  const Tensor count = Tensor::from(ctx, {int64_t(counts.size())}, counts, "cell_count");
  vk::Recorder rec(ctx);
  const ops::CellBins b = ops::cell_binning(rec, cell, count);
  rec.submit_and_wait();
  Got g{b.offsets.download<uint32_t>(), b.list.download<uint32_t>()};
  g.list.resize(g.offsets.back());
  return g;
}

TEST_F(CellBinning, MatchesReference) {
  struct Size {
    int64_t entries, cells, crowd;
  };
  const uint32_t max_cell = ops::max_entries_per_cell(ctx().caps());
  uint64_t seed = 3;
  for (const Size s : std::vector<Size>{
           {1, 1, 0}, {37, 1, 0}, {1, 97, 0}, {13, 301, 0}, {1001, 97, 0}, {4099, 1023, 1}, {20011, 5, 0}}) {
    SCOPED_TRACE(std::to_string(s.entries) + " entries, " + std::to_string(s.cells) + " cells");
    nn::Rng rng(seed++);
    std::vector<int32_t> cell = random_cells(rng, s.entries, s.cells, s.crowd);
    ref::CellBins want = ref::cell_binning(cell, s.cells);
    // Keep every cell within the device's sort limit (a fuller cell is the consumers' refusal).
    for (size_t e = 0; e < cell.size(); ++e)
      if (cell[e] >= 0 && want.counts[size_t(cell[e])] > max_cell) {
        --want.counts[size_t(cell[e])];
        cell[e] = -1;
      }
    want = ref::cell_binning(cell, s.cells);
    const Got got = run(ctx(), cell, want.counts);
    EXPECT_EQ(got.offsets, want.offsets);
    EXPECT_EQ(got.list, want.list);
    EXPECT_EQ(run(ctx(), cell, want.counts).list, got.list) << "repeated run differs";
  }
}

TEST_F(CellBinning, RefusesBadArgumentsAndLimits) {
  const Tensor cell = Tensor::from(ctx(), {3}, std::vector<int32_t>{0, -1, 1}, "entry_cell");
  const Tensor count = Tensor::from(ctx(), {2}, std::vector<uint32_t>{1, 1}, "cell_count");
  const Tensor wrong = Tensor::from(ctx(), {2}, std::vector<float>{1, 1}, "cell_count_f32");
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::cell_binning(rec, cell, wrong), Error);
  EXPECT_THROW(ops::cell_binning(rec, count, count), Error);
  try {
    ops::cell_binning(rec, wrong, count, {"my_op"});
    ADD_FAILURE() << "f32 entry cells accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("my_op"), std::string::npos) << e.what();
  }
  const uint64_t max_cells = ops::max_cells(ctx().caps());
  if (max_cells == UINT64_MAX) GTEST_SKIP() << "no loop limit on this device";
  EXPECT_GT(max_cells, uint64_t(1) << 20);
  const Tensor many = Tensor::empty(ctx(), {int64_t(max_cells) + 1}, DType::u32, "many_cells");
  EXPECT_THROW(ops::cell_binning(rec, cell, many), Error);
}

}  // namespace
}  // namespace uniplane
