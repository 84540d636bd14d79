// Parameter initialisers, drawn on the host from a seeded Rng so runs are reproducible.
// Fans follow PyTorch's convention for a weight of shape (out, in, k...): fan_in = in * prod(k),
// fan_out = out * prod(k); a parameter whose layout differs sets fan_in / fan_out explicitly.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/nn/rng.h"
#include "engine/tensor.h"

namespace uniplane::nn {

enum class InitKind {
  zeros,
  constant,         // a
  uniform,          // U[a, b)
  normal,           // N(a, b^2)
  kaiming_uniform,  // He, for ReLU: U[-sqrt(6 / fan_in), +sqrt(6 / fan_in)) * a (a = gain / sqrt(2))
  kaiming_normal,   // He, for ReLU: N(0, 2 / fan_in) * a^2
  xavier_uniform,   // Glorot: U[-g * sqrt(6 / (fan_in + fan_out)), ...), g = a
  xavier_normal,    // Glorot: N(0, g^2 * 2 / (fan_in + fan_out)), g = a
};

struct Init {
  InitKind kind = InitKind::zeros;
  double a = 0, b = 0;
  int64_t fan_in = 0, fan_out = 0;  // 0: derived from the shape

  static Init zeros() { return {}; }
  static Init constant(double v) { return {InitKind::constant, v, 0}; }
  static Init uniform(double lo, double hi) { return {InitKind::uniform, lo, hi}; }
  static Init normal(double mean, double stddev) { return {InitKind::normal, mean, stddev}; }
  static Init kaiming_uniform() { return {InitKind::kaiming_uniform, 1, 0}; }
  // fan_in 0: derived from the shape; set it where the layout is not (out, in, k...).
  static Init kaiming_normal(int64_t fan_in = 0) { return {InitKind::kaiming_normal, 1, 0, fan_in, 0}; }
  static Init xavier_uniform(double gain = 1) { return {InitKind::xavier_uniform, gain, 0}; }
  static Init xavier_normal(double gain = 1) { return {InitKind::xavier_normal, gain, 0}; }
};

struct Fans {
  int64_t in = 1, out = 1;
};
Fans compute_fans(const Shape& shape, const Init& init);

std::string init_name(const Init& init);  // "kaiming_normal", "uniform(-0.1,0.1)", ...

// numel(shape) values drawn from rng in a fixed order.
std::vector<float> init_values(const Shape& shape, const Init& init, Rng& rng);

}  // namespace uniplane::nn
