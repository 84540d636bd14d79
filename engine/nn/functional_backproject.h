// Tape-aware wrapper (see functional.h) for the back-projection of 2D feature maps into the voxels of a
// fragment level (engine/ops/backproject.h): gradients flow from the mean and std outputs to the maps.
#pragma once

#include <vector>

#include "engine/nn/tape.h"
#include "engine/ops/backproject.h"
#include "engine/tensor.h"

namespace uniplane::nn {

// ops::backproject (same layouts, conventions and limits). With a tape that tracks `features`, records
// the backward: dL/dfeatures from whatever gradients reach `mean` and `std` (one of them may receive
// none: it counts as zero). `count` and `depth` carry no gradient. An empty level records nothing.
ops::BackprojectResult backproject(vk::Recorder& rec, Tape* tape, const ops::FragmentGrid& grid,
                                   const ops::VoxelLevel& level, const Tensor& features,
                                   const std::vector<ops::BackprojectView>& views,
                                   const ops::BackprojectOptions& options = {});

}  // namespace uniplane::nn
