// Bilinear sampling of 2D maps at given points (issue 5 point 1), forward and backward to both the map and
// the points: the standalone form of the sampling inside ops::backproject, for the refinement stage and
// the plane renderer.
//
//   image  (N, H, W, C) f32 channels-last;  points (N, P, 2) f32, (x, y) pixel coordinates;
//   out    (N, P, C): out[n, p] = Σ_taps w · image[n, tap];  valid (N, P) f32, optional: 1 where the point
//          lies in [0, W-1] x [0, H-1] (every tap inside the image), else 0.
// Pixel-centre convention (grid_sample with align_corners=True, the back-projection's): texel (i, j) is
// centred on the integer coordinates (i, j), so the map spans [0, W-1] x [0, H-1]; a point reads the taps
// floor(x) + {0, 1}, floor(y) + {0, 1} with weights 1 - frac and frac. Padding (SamplePadding): zeros, taps
// outside the image read 0 (grid_sample's default); border, the point is clamped to the span first. A NaN
// point samples 0.
//
// Backward (deterministic, no float atomics on any device): the samples are binned by their corner texel
// (integer-atomic counts, then ops::cell_binning's fixed-order scan, scatter and per-cell sort), then every
// texel gathers from its 4 neighbouring cells in a fixed order. On llvmpipe (65535 loop iterations per
// invocation) a cell sorts at most ops::max_entries_per_cell() samples (engine/ops/cell_binning.h) and the
// image at most ops::max_cells() corner cells, (H + 1)(W + 1) per map (refused); a texel next to a fuller
// cell gets NaN gradients, a loud refusal the caller can see (such crowds — hundreds of samples within one
// pixel — are far from the op's use). The point gradient is the derivative on the floor side at integer
// coordinates (where the bilinear kernel has kinks); under border padding it is 0 along an axis where the
// point was clamped.
#pragma once

#include <cstdint>

#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

enum class SamplePadding { zeros, border };

struct BilinearSampleOptions {
  SamplePadding padding = SamplePadding::zeros;
};

// out must be (N, P, C) f32; valid, when defined, (N, P) f32. P may be 0.
void bilinear_sample(vk::Recorder& rec, const Tensor& image, const Tensor& points, const Tensor& out,
                     const Tensor& valid = Tensor(), const BilinearSampleOptions& options = {});

struct BilinearSampleGrads {
  GradOut dimage, dpoints;  // undefined tensors are not computed
};

// grad_out (N, P, C) is dL/dout; dimage (N, H, W, C) and dpoints (N, P, 2) are overwritten or accumulated.
void bilinear_sample_backward(vk::Recorder& rec, const Tensor& image, const Tensor& points,
                              const Tensor& grad_out, const BilinearSampleGrads& grads,
                              const BilinearSampleOptions& options = {});

}  // namespace uniplane::ops
