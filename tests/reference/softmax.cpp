#include "tests/reference/softmax.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uniplane::ref {

std::vector<double> softmax_rows(const std::vector<float>& x, int64_t rows, int64_t cols) {
  return softmax_rows(std::vector<double>(x.begin(), x.end()), rows, cols);
}

std::vector<double> softmax_rows(const std::vector<double>& x, int64_t rows, int64_t cols) {
  std::vector<double> y(x.size());
  for (int64_t r = 0; r < rows; ++r) {
    const size_t e0 = size_t(r * cols);
    double m = -std::numeric_limits<double>::infinity();
    for (int64_t c = 0; c < cols; ++c) m = std::max(m, x[e0 + size_t(c)]);
    double s = 0;
    for (int64_t c = 0; c < cols; ++c) s += std::exp(x[e0 + size_t(c)] - m);
    for (int64_t c = 0; c < cols; ++c) y[e0 + size_t(c)] = std::exp(x[e0 + size_t(c)] - m) / s;
  }
  return y;
}

std::vector<double> softmax_rows_backward(const std::vector<float>& y, const std::vector<float>& dy,
                                          int64_t rows, int64_t cols) {
  std::vector<double> dx(y.size());
  for (int64_t r = 0; r < rows; ++r) {
    const size_t e0 = size_t(r * cols);
    double dot = 0;
    for (int64_t c = 0; c < cols; ++c) dot += double(y[e0 + size_t(c)]) * double(dy[e0 + size_t(c)]);
    for (int64_t c = 0; c < cols; ++c) {
      const size_t e = e0 + size_t(c);
      dx[e] = double(y[e]) * (double(dy[e]) - dot);
    }
  }
  return dx;
}

}  // namespace uniplane::ref
