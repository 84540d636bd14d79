#include "tests/reference/cell_binning.h"

namespace uniplane::ref {

CellBins cell_binning(const std::vector<int32_t>& entry_cell, int64_t cells) {
  CellBins b;
  b.counts.assign(size_t(cells), 0u);
  for (const int32_t c : entry_cell)
    if (c >= 0) ++b.counts[size_t(c)];
  b.offsets.assign(size_t(cells) + 1, 0u);
  for (int64_t c = 0; c < cells; ++c) b.offsets[size_t(c) + 1] = b.offsets[size_t(c)] + b.counts[size_t(c)];
  b.list.assign(b.offsets.back(), 0u);
  std::vector<uint32_t> cursor(b.offsets.begin(), b.offsets.end() - 1);
  // Entries in ascending order, so each cell's segment is filled in ascending order.
  for (size_t e = 0; e < entry_cell.size(); ++e)
    if (entry_cell[e] >= 0) b.list[cursor[size_t(entry_cell[e])]++] = uint32_t(e);
  return b;
}

}  // namespace uniplane::ref
