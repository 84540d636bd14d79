// Per-level pieces of the coarse-to-fine volume (issue 6, point 5) that sit between the 3D network and the
// scaffolding of engine/ops/volume.h: the keep rule (occupancy logit > threshold and seen by enough views)
// and the assembly of a level's network input from the inherited parent features and that level's
// back-projection (engine/ops/backproject.h).
#pragma once

#include <cstdint>

#include "engine/ops/backproject.h"
#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

// (N) u32 mask: 1 where logits[i] > threshold and counts[i] >= min_views (PlanarRecon: logit > 0 and
// count > 1). logits (N) f32, counts (N) i32 (BackprojectResult::count).
Tensor keep_mask(vk::Recorder& rec, const Tensor& logits, const Tensor& counts, float threshold = 0,
                 int32_t min_views = 2);

// (N, Cp + 2C + 2) f32 rows [parent | mean | std | count | depth]: parent (N, Cp) f32 or undefined
// (level 0: Cp = 0), bp.mean and bp.std (N, C), bp.count (N) i32 written as a float (0..V, unscaled),
// bp.depth (N).
Tensor level_input(vk::Recorder& rec, const Tensor& parent, const BackprojectResult& bp);

// Backward of level_input: dy (N, Cp + 2C + 2) split into d_parent (N, Cp; undefined when Cp = 0),
// d_mean and d_std (N, C), each overwritten or accumulated; count and depth take no gradient.
void level_input_backward(vk::Recorder& rec, const Tensor& dy, const GradOut& d_parent, const GradOut& d_mean,
                          const GradOut& d_std);

}  // namespace uniplane::ops
