#include "tests/support/attention_cases.h"

namespace uniplane::test {

const std::vector<AttentionCase>& attention_cases() {
  static const std::vector<AttentionCase> cases = {
      {{7, 45, 1, 4}, true, 8},     {{7, 45, 2, 8}, false, 0},    {{7, 301, 2, 8}, true, 16},
      {{7, 301, 4, 16}, true, 0},   {{13, 45, 4, 4}, true, 24},   {{1, 9, 1, 4}, true, 8},
      {{9, 301, 1, 16}, false, 40}, {{17, 130, 2, 32}, true, 32}, {{5, 67, 1, 64}, true, 0},
      {{12, 12, 4, 8}, false, 8},  // self-attention shape
      {{3, 5, 2, 4}, true, 0},     // fewer keys than one step of 8
      {{6, 64, 2, 4}, true, 16},   // whole mask words only
      {{11, 301, 2, 8}, true, 56},  {{11, 301, 2, 8}, true, 304}, {{11, 301, 2, 8}, true, 1024},  // chunkings
  };
  return cases;
}

std::vector<uint32_t> random_attention_mask(nn::Rng& rng, const ref::AttentionShape& s) {
  const int64_t words = (s.nk + 31) / 32;
  std::vector<uint32_t> m(size_t(s.nq * words), 0u);
  for (int64_t i = 0; i < s.nq; ++i) {
    for (int64_t j = 0; j < 32 * words; ++j) {
      bool on = rng.uniform(0, 1) < 0.3;
      if (i == 0) on = false;
      if (i == 1 % s.nq && s.nq > 1) on = true;
      if (i == 2 && s.nq > 2) on = j == (s.nk * 2) / 3;
      if (j >= s.nk) on = rng.uniform(0, 1) < 0.5 && i != 0;
      if (on) m[size_t(i * words + j / 32)] |= 1u << (j % 32);
    }
  }
  return m;
}

}  // namespace uniplane::test
