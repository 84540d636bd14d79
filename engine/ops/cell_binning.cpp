#include "engine/ops/cell_binning.h"

#include "engine/ops/basic.h"
#include "engine/ops/op_util.h"
#include "engine/ops/rows.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"
#include "engine/vk/recorder.h"

namespace uniplane::ops {

uint64_t max_cells(const vk::DeviceCaps& caps) {
  const uint64_t limit = loop_iteration_limit(caps);
  if (limit == UINT64_MAX) return UINT64_MAX;
  // exclusive_scan walks its chunk of cells / 256 twice per invocation.
  return limit < 64 ? 0 : (limit - 64) / 2 * 256;
}

uint32_t max_entries_per_cell(const vk::DeviceCaps& caps) {
  const uint64_t limit = loop_iteration_limit(caps);
  if (limit == UINT64_MAX) return UINT32_MAX;
  // sort's insertion sort of k entries runs at most k - 1 outer and k (k - 1) / 2 inner iterations.
  uint64_t k = 1;
  while ((k + 1) * (k + 2) / 2 + 64 <= limit) ++k;
  return uint32_t(k);
}

CellBins cell_binning(vk::Recorder& rec, const Tensor& entry_cell, const Tensor& cell_count,
                      const CellBinningOptions& o) {
  const std::string& op = o.name;
  require(entry_cell.defined() && entry_cell.rank() == 1, op, "entry_cell must be an (E) tensor");
  require_dtype(entry_cell, DType::i32, op);
  require(cell_count.defined() && cell_count.rank() == 1 && cell_count.numel() >= 1, op,
          "cell_count must be a (cells) tensor with cells >= 1");
  require_dtype(cell_count, DType::u32, op);
  const int64_t entries = entry_cell.numel(), cells = cell_count.numel();
  require(entries < (int64_t(1) << 31) && cells < (int64_t(1) << 31), op,
          "too many entries or cells for 32-bit indexing");
  vk::Context& ctx = entry_cell.context();
  require(uint64_t(cells) <= max_cells(ctx.caps()), op,
          std::to_string(cells) + " cells: more than the scan's loop limit allows on device '" +
              ctx.caps().name + "' (" + std::to_string(max_cells(ctx.caps())) + ")");
  CellBins b{Tensor::empty(ctx, {cells + 1}, DType::u32, op + "_offsets"),
             Tensor::empty(ctx, {std::max<int64_t>(entries, 1)}, DType::u32, op + "_list")};
  const std::string shape =
      o.shape.empty() ? std::to_string(entries) + " entries, " + std::to_string(cells) + " cells" : o.shape;
  const auto linear = [&](const char* shader) -> const vk::Pipeline& {
    return ctx.pipelines().get(shader, vk::SpecConstants().set(0, kLocal1D));
  };
  const struct { uint32_t cells; } cp{uint32_t(cells)};
  rec.dispatch(ctx.pipelines().get("volume/exclusive_scan"), {cell_count.arg(), b.offsets.arg()}, cp,
               {1, 1, 1}, {op + "_scan", std::to_string(cells), 2.0 * cells, 12.0 * cells});
  if (entries == 0) return b;
  fill_bits(rec, cell_count, 0u);  // reused as the per-cell cursor
  const struct { uint32_t entries; } ep{uint32_t(entries)};
  rec.dispatch(linear("cell_binning/scatter"),
               {entry_cell.arg(), b.offsets.arg(), cell_count.arg(), b.list.arg()}, ep,
               grid_1d(uint64_t(entries)), {op + "_scatter", shape, 0, 16.0 * entries});
  rec.dispatch(linear("cell_binning/sort"), {b.offsets.arg(), b.list.arg()}, cp, grid_1d(cp.cells),
               {op + "_sort", shape, 0, 8.0 * cells + 8.0 * entries});
  return b;
}

}  // namespace uniplane::ops
