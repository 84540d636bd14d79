// The sine positional encoding of 3D points (engine/ops/positional_encoding.h), allocating its output.
// Tape-free: points carry no gradient.
#pragma once

#include "engine/ops/positional_encoding.h"
#include "engine/tensor.h"

namespace uniplane::nn {

using ops::SineEncoding3dOptions;

// (N, options.channels) f32; options.channels must be a positive multiple of 6.
Tensor sine_encoding_3d(vk::Recorder& rec, const Tensor& points, const SineEncoding3dOptions& options);

}  // namespace uniplane::nn
