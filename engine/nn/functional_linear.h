// Tape-aware linear layer (engine/ops/linear.h): y = act(x W^T + b); with a tape the backward to x, the
// weight and the bias.
#pragma once

#include "engine/nn/parameter.h"
#include "engine/nn/tape.h"
#include "engine/ops/activation.h"
#include "engine/tensor.h"

namespace uniplane::nn {

// y = act(x W^T + b), W out x in; bias may be null. Allocates y (rows x out).
Tensor linear(vk::Recorder& rec, Tape* tape, const Tensor& x, const Parameter& weight, const Parameter* bias,
              ops::Activation act);

}  // namespace uniplane::nn
