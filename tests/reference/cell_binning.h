// The reference of ops::cell_binning (engine/ops/cell_binning.h): the entries grouped by cell, each
// cell's in ascending order, and the exclusive prefix sum of the per-cell counts. Exact (integers).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace uniplane::ref {

struct CellBins {
  std::vector<uint32_t> counts;   // (cells)
  std::vector<uint32_t> offsets;  // (cells + 1)
  std::vector<uint32_t> list;     // (binned entries)
};

// entry_cell[e] in [0, cells) or -1 (not binned).
CellBins cell_binning(const std::vector<int32_t>& entry_cell, int64_t cells);

}  // namespace uniplane::ref
