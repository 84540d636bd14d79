// Tape-aware wrapper (see functional.h) for multi-head attention with a boolean mask
// (engine/ops/attention.h): gradients flow to q, k and v; the mask gets none.
#pragma once

#include "engine/nn/tape.h"
#include "engine/ops/attention.h"
#include "engine/tensor.h"

namespace uniplane::nn {

// Allocates and returns out (Nq, C) = attention of q (Nq, C) over k, v (Nk, C) under `mask` (undefined or
// (Nq, ceil(Nk/32)) u32 bits, see ops::attention_forward). Records the backward (to q, k, v) when a tape is
// given and an input requires grad; the log-sum-exp it needs is kept by the closure. q, k and v must be
// distinct tensors when more than one requires grad (their gradients are separate outputs of one backward;
// the backward throws on overlapping gradient targets).
Tensor attention(vk::Recorder& rec, Tape* tape, const Tensor& q, const Tensor& k, const Tensor& v,
                 const Tensor& mask, const ops::AttentionOptions& options);

}  // namespace uniplane::nn
