// Cell binning: the entries of a set grouped by the cell each falls in, every cell's entries in ascending
// entry order. It is the shared middle of the deterministic backwards that gather instead of scattering
// with float atomics (ops::backproject_backward, ops::bilinear_sample_backward): their own first pass
// assigns each entry (a voxel's sample in a view, a sample point) a cell (a texel, a corner) and counts
// the cells with an integer atomic; this op turns those counts into a sorted list; their last pass lets
// every cell's neighbours gather over it in a fixed order.
//
//   entry_cell (E) i32: the cell of entry e, in [0, cells), or -1 for an entry that is not binned;
//   cell_count (cells) u32: how many entries name each cell (exact; any order of counting gives it).
//     Consumed: the op reuses it as its scatter cursor, so its values afterwards are unspecified.
//   Result: offsets (cells + 1) u32, the exclusive prefix sum of the counts (offsets[cells] = the binned
//     entries); list (E) u32, cell c's entries at list[offsets[c] .. offsets[c + 1]) in ascending order
//     (slots past offsets[cells] are unspecified).
// Passes: volume/exclusive_scan (one workgroup, a fixed order), cell_binning/scatter (a slot per entry
// from an integer atomic cursor), cell_binning/sort (an insertion sort per cell); deterministic on every
// device.
//
// Limits, each refused loudly: E and cells below 2^31; on a device with a loop limit (llvmpipe: 65535
// iterations per invocation) the scan walks cells / 256 twice per invocation, so cells is at most
// max_cells(); a cell's sort runs k (k - 1) / 2 inner iterations, so a cell may hold at most
// max_entries_per_cell() entries: a fuller cell is not sorted (it may stay out of order), and its
// consumers must refuse it (the gathers give NaN there, loudly, rather than a wrong sum).
#pragma once

#include <cstdint>
#include <string>

#include "engine/tensor.h"
#include "engine/vk/caps.h"

namespace uniplane::ops {

struct CellBins {
  Tensor offsets;  // (cells + 1) u32
  Tensor list;     // (E) u32
};

struct CellBinningOptions {
  // Prefix of the dispatches' profiler names (e.g. "backproject": backproject_scan, _scatter, _sort) and
  // of the refusals, so that a profile names the op that binned.
  std::string name = "cell_binning";
  std::string shape;  // shape text for the profiler; empty: the entry and cell counts
};

CellBins cell_binning(vk::Recorder& rec, const Tensor& entry_cell, const Tensor& cell_count,
                      const CellBinningOptions& options = {});

// The most cells the scan takes on this device (UINT64_MAX where loops are unlimited).
uint64_t max_cells(const vk::DeviceCaps& caps);
// The most entries one cell may hold and still be sorted on this device (UINT32_MAX where loops are
// unlimited).
uint32_t max_entries_per_cell(const vk::DeviceCaps& caps);

}  // namespace uniplane::ops
