// A seeded host random-number generator whose streams are the same on every platform and standard
// library (std:: distributions are not: their algorithms are implementation-defined). Parameter
// initialisation and test data draw from it, so runs are reproducible bit for bit.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

namespace uniplane::nn {

// SplitMix64 step: seeds and mixes.
inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// FNV-1a of a name, to derive a per-parameter stream from (seed, name).
inline uint64_t hash_name(std::string_view s) {
  uint64_t h = 0xCBF29CE484222325ull;
  for (char c : s) h = (h ^ uint8_t(c)) * 0x100000001B3ull;
  return h;
}

// xoshiro256** (Blackman & Vigna).
class Rng {
 public:
  explicit Rng(uint64_t seed);
  Rng(uint64_t seed, std::string_view stream) : Rng(seed ^ hash_name(stream)) {}

  uint64_t next_u64();
  double uniform();                      // [0, 1), 53 bits
  double uniform(double lo, double hi);  // [lo, hi)
  double normal();                       // standard normal (Box-Muller, both values used)
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  uint64_t below(uint64_t n);  // [0, n), unbiased

 private:
  uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0;
};

// A seeded random subset: `keep` of the indices [0, n) in increasing order (all of them when keep >= n).
// Deterministic for (n, keep, seed) on every platform (SplitMix64, partial Fisher-Yates); the training
// caps of a coarse-to-fine pass draw their kept voxels with it.
std::vector<int32_t> random_keep(int64_t n, int64_t keep, uint64_t seed);

}  // namespace uniplane::nn
