#include "tests/reference/batch_norm.h"

#include <cmath>
#include <cstddef>

namespace uniplane::ref {

BatchNormForward batch_norm_train(const std::vector<double>& x, int64_t m, int64_t c,
                                  const std::vector<double>& gamma, const std::vector<double>& beta,
                                  double eps) {
  BatchNormForward f;
  f.mean.assign(std::size_t(c), 0.0);
  f.var.assign(std::size_t(c), 0.0);
  for (int64_t r = 0; r < m; ++r)
    for (int64_t k = 0; k < c; ++k) f.mean[std::size_t(k)] += x[std::size_t(r * c + k)] / double(m);
  for (int64_t r = 0; r < m; ++r)
    for (int64_t k = 0; k < c; ++k) {
      const double d = x[std::size_t(r * c + k)] - f.mean[std::size_t(k)];
      f.var[std::size_t(k)] += d * d / double(m);
    }
  f.y = batch_norm_eval(x, m, c, gamma, beta, f.mean, f.var, eps);
  return f;
}

std::vector<double> batch_norm_eval(const std::vector<double>& x, int64_t m, int64_t c,
                                    const std::vector<double>& gamma, const std::vector<double>& beta,
                                    const std::vector<double>& mean, const std::vector<double>& var,
                                    double eps) {
  std::vector<double> y(x.size());
  for (int64_t r = 0; r < m; ++r)
    for (int64_t k = 0; k < c; ++k) {
      const std::size_t i = std::size_t(r * c + k), j = std::size_t(k);
      y[i] = gamma[j] * (x[i] - mean[j]) / std::sqrt(var[j] + eps) + beta[j];
    }
  return y;
}

}  // namespace uniplane::ref
