// The bilinear-sampling tests' shapes and sample points (tests/bilinear_sample_test.cpp,
// tests/ops/bilinear_sample.cpp).
#pragma once

#include <cstdint>
#include <vector>

#include "engine/nn/rng.h"
#include "tests/reference/bilinear_sample.h"

namespace uniplane::test {

// Odd sizes, both paddings, and more quads than one invocation's group of 8.
const std::vector<ref::BilinearShape>& bilinear_shapes();

// (n, p, 2) points for an image of w x h: random inside, random outside (up to 2 pixels beyond), exactly
// on pixel centres, on the four borders, on the corners, and one NaN.
std::vector<float> mixed_points(nn::Rng& rng, int64_t n, int64_t p, int64_t h, int64_t w);

}  // namespace uniplane::test
