#include "host/decoder/key_selection.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/nn/rng.h"
#include "engine/util/error.h"

namespace uniplane::decoder {

std::vector<int32_t> select_key_rows(const std::vector<float>& logits, const PlaneDecoderConfig& config,
                                     uint64_t seed) {
  config.validate("select_key_rows");
  if (logits.size() > size_t(INT32_MAX))
    throw Error("select_key_rows: " + std::to_string(logits.size()) + " voxels exceed the i32 row range");
  // sigmoid(x) >= τ  <=>  x >= log(τ / (1 - τ)), compared in double so no voxel flips at the boundary.
  const double threshold = std::log(config.key_threshold / (1.0 - config.key_threshold));
  std::vector<int32_t> rows;
  for (size_t i = 0; i < logits.size(); ++i) {
    if (!std::isfinite(logits[i]))
      throw Error("select_key_rows: occupancy logit of row " + std::to_string(i) + " is not finite");
    if (double(logits[i]) >= threshold) rows.push_back(int32_t(i));
  }
  const size_t cap = size_t(config.key_cap);
  if (rows.size() <= cap) return rows;
  if (config.key_cap_rule == KeyCapRule::top_occupancy) {
    std::stable_sort(rows.begin(), rows.end(), [&](int32_t a, int32_t b) { return logits[a] > logits[b]; });
  } else {
    nn::Rng rng(seed, "select_key_rows");
    for (size_t i = 0; i < cap; ++i)  // partial Fisher-Yates: the first cap entries are the subset
      std::swap(rows[i], rows[i + size_t(rng.below(rows.size() - i))]);
  }
  rows.resize(cap);
  std::sort(rows.begin(), rows.end());
  return rows;
}

}  // namespace uniplane::decoder
