// The attention tests' shapes and random masks (tests/attention_test.cpp, tests/ops/attention.cpp).
#pragma once

#include <cstdint>
#include <vector>

#include "engine/nn/rng.h"
#include "tests/reference/attention.h"

namespace uniplane::test {

struct AttentionCase {
  ref::AttentionShape s;
  bool masked;
  int64_t chunk_keys;  // fused kernel; 0 automatic
};

// Nq not a multiple of 8, Nk not a multiple of 8 or 32, heads 1/2/4, head_dim 4..64, forced tiny chunks
// so the combine sees many partials, and one shape in chunks of 56, 304 and 1024 keys (one chunk).
const std::vector<AttentionCase>& attention_cases();

// (nq, ceil(nk / 32)) words, ~30% of the bits set; row 0 fully blocked (attends every key), row 1 fully
// open, row 2 a single key, and stray bits past nk in the last word (ignored).
std::vector<uint32_t> random_attention_mask(nn::Rng& rng, const ref::AttentionShape& s);

}  // namespace uniplane::test
