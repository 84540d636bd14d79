#include "tests/support/bilinear_cases.h"

#include <cmath>
#include <limits>

namespace uniplane::test {

const std::vector<ref::BilinearShape>& bilinear_shapes() {
  static const std::vector<ref::BilinearShape> shapes = {{1, 1, 1, 1, 9, false},
                                                         {2, 5, 7, 3, 37, false},
                                                         {3, 7, 4, 8, 29, true},
                                                         {1, 9, 11, 5, 61, true},
                                                         {2, 3, 6, 4, 41, false},
                                                         {1, 2, 3, 13, 17, true},
                                                         // more quads than one invocation's group of 8
                                                         {1, 3, 4, 37, 11, false},
                                                         {1, 4, 3, 36, 9, true}};
  return shapes;
}

std::vector<float> mixed_points(nn::Rng& rng, int64_t n, int64_t p, int64_t h, int64_t w) {
  std::vector<float> v(size_t(2 * n * p));
  for (int64_t e = 0; e < n * p; ++e) {
    float x = 0, y = 0;
    const double W1 = double(w - 1), H1 = double(h - 1);
    switch (e % 8) {
      case 0:
      case 1:
        x = float(rng.uniform(0, W1)), y = float(rng.uniform(0, H1));
        break;
      case 2:
        x = float(rng.uniform(-2, W1 + 2)), y = float(rng.uniform(-2, H1 + 2));
        break;
      case 3:
        x = float(std::floor(rng.uniform(0, double(w)))), y = float(std::floor(rng.uniform(0, double(h))));
        break;
      case 4:
        x = float(rng.uniform(0, W1)), y = (e / 8) % 2 ? float(H1) : 0.0f;
        break;
      case 5:
        x = (e / 8) % 2 ? float(W1) : 0.0f, y = float(rng.uniform(0, H1));
        break;
      case 6:
        x = (e / 8) % 2 ? float(W1) : float(rng.uniform(-1.5, -0.5)), y = float(rng.uniform(H1, H1 + 1.5));
        break;
      default:
        x = e == 7 ? std::numeric_limits<float>::quiet_NaN() : float(rng.uniform(-1, 0)),
        y = float(rng.uniform(0, H1));
    }
    v[size_t(2 * e)] = x;
    v[size_t(2 * e + 1)] = y;
  }
  return v;
}

}  // namespace uniplane::test
