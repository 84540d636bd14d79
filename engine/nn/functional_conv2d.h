// Tape-aware conv2d (engine/ops/conv2d), like nn::linear in functional.h: runs the forward and, when an
// input requires grad, records a closure calling ops::conv2d_backward with the tape's gradient targets.
#pragma once

#include "engine/nn/parameter.h"
#include "engine/nn/tape.h"
#include "engine/ops/conv2d.h"
#include "engine/tensor.h"

namespace uniplane::nn {

// y = act(conv(x, W) + b): x N x H x W x Cin, weight Cout x k x k x Cin/groups, bias (may be null) Cout.
// Allocates y (N x Ho x Wo x Cout).
Tensor conv2d(vk::Recorder& rec, Tape* tape, const Tensor& x, const Parameter& weight, const Parameter* bias,
              const ops::Conv2dParams& params);

}  // namespace uniplane::nn
