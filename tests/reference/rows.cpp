#include "tests/reference/rows.h"

#include <cstddef>

namespace uniplane::ref {

std::vector<double> gather_rows(const std::vector<double>& src, int64_t cols,
                                const std::vector<int32_t>& rows) {
  std::vector<double> y;
  y.reserve(rows.size() * size_t(cols));
  for (int32_t r : rows) y.insert(y.end(), src.begin() + r * cols, src.begin() + (r + 1) * cols);
  return y;
}

std::vector<double> concat_rows(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> y = a;
  y.insert(y.end(), b.begin(), b.end());
  return y;
}

std::vector<double> matmul_nt(const std::vector<double>& a, const std::vector<double>& b, int64_t m,
                              int64_t n, int64_t k) {
  std::vector<double> y(size_t(m * n), 0.0);
  for (int64_t i = 0; i < m; ++i)
    for (int64_t j = 0; j < n; ++j) {
      double s = 0;
      for (int64_t q = 0; q < k; ++q) s += a[size_t(i * k + q)] * b[size_t(j * k + q)];
      y[size_t(i * n + j)] = s;
    }
  return y;
}

}  // namespace uniplane::ref
