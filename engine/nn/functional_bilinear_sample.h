// Tape-aware wrapper (see functional.h) for bilinear sampling of 2D maps at points
// (engine/ops/bilinear_sample.h): gradients flow to the image, the points, or both.
#pragma once

#include "engine/nn/tape.h"
#include "engine/ops/bilinear_sample.h"
#include "engine/tensor.h"

namespace uniplane::nn {

// out (N, P, C) = bilinear samples of image (N, H, W, C) at points (N, P, 2), pixel coordinates in the
// align_corners=True frame (pixel centre i at coordinate i).
Tensor bilinear_sample(vk::Recorder& rec, Tape* tape, const Tensor& image, const Tensor& points,
                       const ops::BilinearSampleOptions& options = {});

}  // namespace uniplane::nn
