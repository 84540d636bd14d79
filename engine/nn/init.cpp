#include "engine/nn/init.h"

#include <cmath>
#include <sstream>

#include "engine/util/error.h"

namespace uniplane::nn {

Fans compute_fans(const Shape& shape, const Init& init) {
  Fans f;
  if (shape.size() == 1) {
    f.in = f.out = shape[0];
  } else if (shape.size() >= 2) {
    int64_t receptive = 1;
    for (size_t i = 2; i < shape.size(); ++i) receptive *= shape[i];
    f.out = shape[0] * receptive;
    f.in = shape[1] * receptive;
  }
  if (init.fan_in > 0) f.in = init.fan_in;
  if (init.fan_out > 0) f.out = init.fan_out;
  return f;
}

std::string init_name(const Init& init) {
  std::ostringstream s;
  switch (init.kind) {
    case InitKind::zeros:
      return "zeros";
    case InitKind::constant:
      s << "constant(" << init.a << ")";
      break;
    case InitKind::uniform:
      s << "uniform(" << init.a << "," << init.b << ")";
      break;
    case InitKind::normal:
      s << "normal(" << init.a << "," << init.b << ")";
      break;
    case InitKind::kaiming_uniform:
      s << "kaiming_uniform(" << init.a << ")";
      break;
    case InitKind::kaiming_normal:
      s << "kaiming_normal(" << init.a << ")";
      break;
    case InitKind::xavier_uniform:
      s << "xavier_uniform(" << init.a << ")";
      break;
    case InitKind::xavier_normal:
      s << "xavier_normal(" << init.a << ")";
      break;
  }
  return s.str();
}

std::vector<float> init_values(const Shape& shape, const Init& init, Rng& rng) {
  const int64_t n = shape_numel(shape);
  std::vector<float> v(size_t(n), 0.0f);
  const Fans fans = compute_fans(shape, init);
  if (fans.in <= 0 || fans.out <= 0)
    throw Error("init " + init_name(init) + ": shape " + shape_string(shape) + " has no fan");
  double lo = 0, hi = 0, mean = 0, stddev = 0;
  bool uniform = false, normal = false;
  switch (init.kind) {
    case InitKind::zeros:
      return v;
    case InitKind::constant:
      for (float& x : v) x = float(init.a);
      return v;
    case InitKind::uniform:
      lo = init.a, hi = init.b, uniform = true;
      break;
    case InitKind::normal:
      mean = init.a, stddev = init.b, normal = true;
      break;
    case InitKind::kaiming_uniform:
      hi = init.a * std::sqrt(6.0 / double(fans.in)), lo = -hi, uniform = true;
      break;
    case InitKind::kaiming_normal:
      stddev = init.a * std::sqrt(2.0 / double(fans.in)), normal = true;
      break;
    case InitKind::xavier_uniform:
      hi = init.a * std::sqrt(6.0 / double(fans.in + fans.out)), lo = -hi, uniform = true;
      break;
    case InitKind::xavier_normal:
      stddev = init.a * std::sqrt(2.0 / double(fans.in + fans.out)), normal = true;
      break;
  }
  if (uniform)
    for (float& x : v) x = float(rng.uniform(lo, hi));
  if (normal)
    for (float& x : v) x = float(rng.normal(mean, stddev));
  return v;
}

}  // namespace uniplane::nn
