#include "tests/reference/layer_norm.h"

#include <cmath>
#include <cstddef>

namespace uniplane::ref {

LayerNormRef layer_norm(const std::vector<double>& v, int64_t rows, int64_t c,
                        const std::vector<double>& gamma, const std::vector<double>& beta, double eps) {
  LayerNormRef out{std::vector<double>(v.size()), std::vector<double>(size_t(rows)),
                   std::vector<double>(size_t(rows))};
  for (int64_t r = 0; r < rows; ++r) {
    const double* row = v.data() + r * c;
    double s = 0;
    for (int64_t j = 0; j < c; ++j) s += row[j];
    const double mean = s / double(c);
    double m2 = 0;
    for (int64_t j = 0; j < c; ++j) m2 += (row[j] - mean) * (row[j] - mean);
    const double rstd = 1.0 / std::sqrt(m2 / double(c) + eps);
    for (int64_t j = 0; j < c; ++j)
      out.y[size_t(r * c + j)] = (row[j] - mean) * rstd * gamma[size_t(j)] + beta[size_t(j)];
    out.mean[size_t(r)] = mean;
    out.rstd[size_t(r)] = rstd;
  }
  return out;
}

LayerNormBackwardRef layer_norm_backward(const std::vector<double>& v, int64_t rows, int64_t c,
                                         const std::vector<double>& gamma, const std::vector<double>& dy,
                                         double eps) {
  const LayerNormRef f = layer_norm(v, rows, c, gamma, std::vector<double>(size_t(c), 0.0), eps);
  LayerNormBackwardRef out{std::vector<double>(v.size()), std::vector<double>(size_t(c), 0.0),
                           std::vector<double>(size_t(c), 0.0)};
  for (int64_t r = 0; r < rows; ++r) {
    const double mean = f.mean[size_t(r)], rstd = f.rstd[size_t(r)];
    double a = 0, b = 0;
    for (int64_t j = 0; j < c; ++j) {
      const size_t i = size_t(r * c + j);
      const double xhat = (v[i] - mean) * rstd, g = gamma[size_t(j)] * dy[i];
      a += g;
      b += g * xhat;
      out.dgamma[size_t(j)] += dy[i] * xhat;
      out.dbeta[size_t(j)] += dy[i];
    }
    a /= double(c);
    b /= double(c);
    for (int64_t j = 0; j < c; ++j) {
      const size_t i = size_t(r * c + j);
      const double xhat = (v[i] - mean) * rstd;
      out.dv[i] = rstd * (gamma[size_t(j)] * dy[i] - a - xhat * b);
    }
  }
  return out;
}

std::vector<double> add(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> y(a.size());
  for (size_t i = 0; i < a.size(); ++i) y[i] = a[i] + b[i];
  return y;
}

}  // namespace uniplane::ref
