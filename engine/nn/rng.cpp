#include "engine/nn/rng.h"

#include <algorithm>
#include <cmath>

#include "engine/ops/op_util.h"

namespace uniplane::nn {

namespace {
uint64_t rotl(uint64_t x, int k) {
  return (x << k) | (x >> (64 - k));
}

// Uniform in [0, bound): modulo with rejection of the last partial range (no modulo bias).
uint64_t uniform_below(uint64_t& state, uint64_t bound) {
  for (;;) {
    const uint64_t x = splitmix64(state);
    const uint64_t r = x % bound;
    if (x - r <= UINT64_MAX - (bound - 1)) return r;
  }
}
}  // namespace

Rng::Rng(uint64_t seed) {
  uint64_t st = seed;
  for (uint64_t& s : s_) s = splitmix64(st);
}

uint64_t Rng::next_u64() {
  const uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() {
  return double(next_u64() >> 11) * 0x1.0p-53;
}

double Rng::uniform(double lo, double hi) {
  return lo + (hi - lo) * uniform();
}

double Rng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u1 = uniform();
  while (u1 <= 0.0) u1 = uniform();
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * M_PI * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

uint64_t Rng::below(uint64_t n) {
  if (n <= 1) return 0;
  const uint64_t limit = UINT64_MAX - UINT64_MAX % n;  // reject the incomplete last bucket
  uint64_t x = next_u64();
  while (x >= limit) x = next_u64();
  return x % n;
}

std::vector<int32_t> random_keep(int64_t n, int64_t keep, uint64_t seed) {
  ops::require(n >= 0 && n < (int64_t(1) << 31), "coarse to fine", "random_keep: n out of range");
  keep = std::clamp<int64_t>(keep, 0, n);
  std::vector<int32_t> idx(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) idx[size_t(i)] = int32_t(i);
  uint64_t state = seed;
  for (int64_t i = 0; i < keep; ++i) {
    const int64_t j = i + int64_t(uniform_below(state, uint64_t(n - i)));
    std::swap(idx[size_t(i)], idx[size_t(j)]);
  }
  idx.resize(size_t(keep));
  std::sort(idx.begin(), idx.end());
  return idx;
}

}  // namespace uniplane::nn
