// Where an op's backward writes a gradient: the one gradient-target type of the op families and the tape
// (nn::Tape::grad_target hands these out). `accumulate` adds to the tensor's contents, otherwise the op
// overwrites every element. An undefined tensor means that gradient is not wanted.
#pragma once

#include "engine/tensor.h"

namespace uniplane::ops {

struct GradOut {
  Tensor tensor;
  bool accumulate = false;
};

}  // namespace uniplane::ops
