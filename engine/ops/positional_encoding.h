// Sine positional encoding of 3D points, the 3D form of Mask2Former's PositionEmbeddingSine(normalize=True)
// for the plane decoder's keys (voxel centres). Each point p (N, 3) f32 is normalised per axis to
// u_a = (p_a - origin_a) / extent_a (0..1 inside the box; points outside it are encoded all the same), times
// 2 pi. With F = C / 3 channels per axis (C a multiple of 6, so F is even) the channel layout of out (N, C)
// is
//   out[n, a F + i] = sin(2 pi u_a / freq_i) for even i,  cos(2 pi u_a / freq_i) for odd i,
//   freq_i = temperature^(2 floor(i / 2) / F),   i in [0, F),  axis a = 0 (x), 1 (y), 2 (z),
// i.e. [x: sin f0, cos f0, sin f1, cos f1, ... | y: ... | z: ...] (PyTorch's interleaved sin/cos stack,
// axes in x, y, z order). Forward only: points carry no gradient (they are voxel coordinates, not
// learned), so there is no backward and nothing to record on a tape.
#pragma once

#include <array>
#include <cstdint>

#include "engine/tensor.h"

namespace uniplane::ops {

struct SineEncoding3dOptions {
  std::array<float, 3> origin{0.0f, 0.0f, 0.0f};  // world position mapped to u = 0
  std::array<float, 3> extent{1.0f, 1.0f, 1.0f};  // box size per axis (> 0): maps to u = 1
  float temperature = 10000.0f;                   // > 0
  // Output width C for nn::sine_encoding_3d (which allocates); sine_encoding_3d takes out's width and
  // checks this against it unless it is 0.
  int64_t channels = 0;
};

// points (N, 3) f32, out (N, C) f32 with C a positive multiple of 6; N may be 0.
void sine_encoding_3d(vk::Recorder& rec, const Tensor& points, const SineEncoding3dOptions& options,
                      const Tensor& out);

}  // namespace uniplane::ops
