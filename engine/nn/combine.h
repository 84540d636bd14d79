// Tape-aware ops that combine feature maps: a sum (residual connections) and the FPN's fused nearest 2x
// upsample + lateral add (engine/ops/upsample.h). Gradients accumulate into the tape's targets.
#pragma once

#include "engine/nn/tape.h"
#include "engine/ops/activation.h"
#include "engine/tensor.h"

namespace uniplane::nn {

// a + b (equal shapes). Allocates the result.
Tensor add(vk::Recorder& rec, Tape* tape, const Tensor& a, const Tensor& b);

// upsample_nearest2x(x) + skip (skip undefined: none), x N x H x W x C. Allocates N x 2H x 2W x C.
Tensor upsample_nearest2x(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& skip);

}  // namespace uniplane::nn
