// Tape-aware wrappers (see functional.h) for the per-level pieces of the coarse-to-fine volume
// (engine/ops/level_input.h, engine/ops/volume.h): the assembly of a level's network input and the
// inheritance of parent features by the 8 children of a kept voxel.
#pragma once

#include "engine/nn/tape.h"
#include "engine/ops/backproject.h"
#include "engine/tensor.h"

namespace uniplane::nn {

// (N, Cp + 2C + 2) rows [parent | mean | std | count | depth] (ops::level_input; parent undefined at
// level 0). With a tape, gradients flow to whichever of parent, bp.mean and bp.std require grad; count and
// depth take none.
Tensor level_input(vk::Recorder& rec, Tape* tape, const Tensor& parent, const ops::BackprojectResult& bp);

// child (8M, C) = each row of parent (M, C) repeated for its 8 children (ops::repeat_children, the
// order of ops::split_children). Backward: the sum of the 8 child rows (ops::repeat_children_backward).
Tensor repeat_children(vk::Recorder& rec, Tape* tape, const Tensor& parent);

}  // namespace uniplane::nn
