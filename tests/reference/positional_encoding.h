// Double-precision reference for ops::sine_encoding_3d (engine/ops/positional_encoding.h), written the way
// Mask2Former's PositionEmbeddingSine computes it: positions scaled to [0, 2 pi], divided by
// dim_t = T^(2 (i // 2) / F), sin of the even channels and cos of the odd ones, interleaved.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace uniplane::ref {

// points (N, 3) row-major; returns (N, C), axes x, y, z in that order, F = C / 3 channels each.
std::vector<double> sine_encoding_3d(const std::vector<double>& points, int64_t c,
                                     const std::array<double, 3>& origin, const std::array<double, 3>& extent,
                                     double temperature);

}  // namespace uniplane::ref
