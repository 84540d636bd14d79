#include "tests/reference/positional_encoding.h"

#include <cmath>
#include <cstddef>
#include <numbers>

namespace uniplane::ref {

std::vector<double> sine_encoding_3d(const std::vector<double>& points, int64_t c,
                                     const std::array<double, 3>& origin, const std::array<double, 3>& extent,
                                     double temperature) {
  const int64_t n = int64_t(points.size() / 3), f = c / 3;
  std::vector<double> out(size_t(n * c));
  for (int64_t p = 0; p < n; ++p)
    for (int64_t a = 0; a < 3; ++a) {
      const double u =
          (points[size_t(p * 3 + a)] - origin[size_t(a)]) / extent[size_t(a)] * 2 * std::numbers::pi;
      for (int64_t i = 0; i < f; ++i) {
        const double dim_t = std::pow(temperature, double(2 * (i / 2)) / double(f));
        out[size_t(p * c + a * f + i)] = i % 2 == 0 ? std::sin(u / dim_t) : std::cos(u / dim_t);
      }
    }
  return out;
}

}  // namespace uniplane::ref
