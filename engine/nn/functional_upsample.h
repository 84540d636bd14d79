// Tape-aware FPN upsample (engine/ops/upsample.h): the fused nearest 2x upsample + lateral add. Gradients
// accumulate into the tape's targets.
#pragma once

#include "engine/nn/tape.h"
#include "engine/tensor.h"

namespace uniplane::nn {

// upsample_nearest2x(x) + skip (skip undefined: none), x N x H x W x C. Allocates N x 2H x 2W x C.
Tensor upsample_nearest2x(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& skip);

}  // namespace uniplane::nn
