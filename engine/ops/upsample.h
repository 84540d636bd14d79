// Nearest-neighbour 2x upsampling, f32, channels-last (the FPN's F.interpolate(scale_factor=2,
// mode="nearest")):
//   x  N x H x W x C,   y  N x 2H x 2W x C,   y[n, Y, X, c] = x[n, Y/2, X/2, c] (+ skip[n, Y, X, c]).
// The optional skip operand fuses the FPN's "upsample, then add the lateral 1x1" into one pass.
// Backward: dx[n, y, x, c] = the sum of dy over its 2x2 block in a fixed order (a gather, deterministic);
// the skip's gradient is dy itself, which callers route without a copy.
// Bilinear sampling of a feature map at given points is ops::bilinear_sample (engine/ops/bilinear_sample.h);
// the back-projection (engine/ops/backproject.h) has its own fused sampling.
#pragma once

#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

// skip may be undefined; when defined it has y's shape. y must not alias x or skip.
void upsample_nearest2x(vk::Recorder& rec, const Tensor& x, const Tensor& skip, const Tensor& y);

// dy N x 2H x 2W x C; dx.tensor N x H x W x C, overwritten or accumulated into.
void upsample_nearest2x_backward(vk::Recorder& rec, const Tensor& dy, const GradOut& dx);

}  // namespace uniplane::ops
