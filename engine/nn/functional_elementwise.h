// Tape-aware elementwise ops (engine/ops/elementwise.h): a standalone activation and a sum of two
// tensors (residual connections). Gradients accumulate into the tape's targets.
#pragma once

#include "engine/nn/tape.h"
#include "engine/ops/activation.h"
#include "engine/tensor.h"

namespace uniplane::nn {

// y = act(x), a standalone activation (e.g. after a norm). Allocates y.
Tensor activation(vk::Recorder& rec, Tape* tape, const Tensor& x, ops::Activation act);

// a + b (equal shapes). Allocates the result.
Tensor add(vk::Recorder& rec, Tape* tape, const Tensor& a, const Tensor& b);

}  // namespace uniplane::nn
