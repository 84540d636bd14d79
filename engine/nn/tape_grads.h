// The lookups every tape-aware op wrapper needs in its backward closure. Each gives the gradient in the
// shape of the tensor it is asked about: a reshape of a tensor shares its gradient's elements, and the
// view that first received the gradient may have had another shape.
#pragma once

#include "engine/nn/tape.h"
#include "engine/ops/grad_out.h"
#include "engine/tensor.h"
#include "engine/vk/recorder.h"

namespace uniplane::nn {

// Where a backward writes the gradient of `t`: its gradient tensor and whether to accumulate into it.
ops::GradOut target_of(vk::Recorder& rec, Tape& tape, const Tensor& t);

// grad(t) += dy (dy in t's shape): the tape's zero-filled gradient of t, then an in-place add; for a
// wrapper whose op has no accumulating backward (a sum's terms, a lateral skip).
void accumulate_into(vk::Recorder& rec, Tape& tape, const Tensor& t, const Tensor& dy);

// The gradient flowing into the output `y` of op `op`, in y's shape; throws if the tape holds none.
Tensor upstream(const Tape& tape, const Tensor& y, const char* op);

// The gradient flowing into `y` in y's shape, or an undefined tensor when nothing downstream used y.
Tensor upstream_if_any(const Tape& tape, const Tensor& y);

}  // namespace uniplane::nn
