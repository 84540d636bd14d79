// Scaffolding of the coarse-to-fine fragment volume (NeuralRecon/PlanarRecon FragNet): the dense level-0
// grid, the split of kept voxels into 8 children for the next level, children inheriting their parent's
// features, and a dense int32 index grid per level (-1 empty) for neighbour lookups.
//
// Conventions (DESIGN §3, research/planarrecon.md §3): a voxel is named by integer coordinates at the
// finest resolution plus its level's stride (coordinates are multiples of the stride). Voxel c sits at the
// world point origin + c · voxel_size, with no half-voxel offset (PlanarRecon's back_project). Coordinate
// lists are (N, 4) int32 rows (x, y, z, 0); the fourth column is reserved (a batch index later) and kept 0
// so a row is one rgba32i texel. A 96³ fragment at 4 cm has levels of stride 4 / 2 / 1 (16 / 8 / 4 cm);
// level 0 is the dense 24³ grid.
#pragma once

#include <array>
#include <cstdint>

#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

struct FragmentGrid {
  std::array<double, 3> origin{0, 0, 0};    // world position of finest voxel (0, 0, 0), metres
  double voxel_size = 0.04;                 // finest voxel edge, metres
  std::array<int32_t, 3> dims{96, 96, 96};  // finest voxels along x, y, z
};

// Voxels along each axis at `stride`: ceil(dims / stride).
std::array<int32_t, 3> level_dims(const FragmentGrid& grid, int stride);

struct VoxelLevel {
  int stride = 1;
  Tensor coords;  // (N, 4) i32

  int64_t size() const { return coords.defined() ? coords.dim(0) : 0; }
};

// Every voxel of the level grid at `stride`, linear order x fastest, then y, then z (the order of
// index_grid's cells, so voxel n of a dense level has cell n).
VoxelLevel dense_level(vk::Context& ctx, vk::Recorder& rec, const FragmentGrid& grid, int stride);

// The next level: 8 children per kept voxel at offsets {0, stride/2} per axis, child 8m + o with
// o = ox + 2·oy + 4·oz; stride must be even. Children are not clipped to the fragment (with dims a
// multiple of the coarsest stride, as 96 is, none fall outside).
VoxelLevel split_children(vk::Recorder& rec, const VoxelLevel& kept);

// The voxels of `level` whose mask entry is non-zero ((N) i32 or u32; e.g. occupancy logit > 0 and
// seen by >= 2 views), in input order, and `rows`: the input row of each kept voxel (for gathering its
// features). Deterministic (per-block counts, a fixed-order scan, in-order writes). The kept count must
// reach the host to size the outputs, so this submits and waits: the mask must be ready (its producer
// submitted and finished).
struct VoxelSelection {
  VoxelLevel level;
  Tensor rows;  // (M) i32
};
VoxelSelection select_voxels(vk::Context& ctx, const VoxelLevel& level, const Tensor& mask);

// child (8M, C) = parent (M, C) row repeated for each of its 8 children (feature inheritance).
void repeat_children(vk::Recorder& rec, const Tensor& parent, const Tensor& child);
// Its backward: d_parent (M, C) = the sum of the 8 child rows of d_child (8M, C) per parent, in child
// order (deterministic), overwritten or accumulated.
void repeat_children_backward(vk::Recorder& rec, const Tensor& d_child, const GradOut& d_parent);

// Dense (nz, ny, nx) int32 grid of the level (level_dims): the id of the voxel at each cell, -1 where
// there is none. Coordinates outside the fragment or not multiples of the stride are skipped; duplicate
// coordinates keep the largest voxel id (deterministic).
Tensor index_grid(vk::Recorder& rec, const FragmentGrid& grid, const VoxelLevel& level);

}  // namespace uniplane::ops
