#include "tests/reference/group_norm.h"

#include <cmath>

namespace uniplane::ref {

std::vector<double> group_norm_stats(const std::vector<double>& x, int64_t rows, int64_t channels, int groups,
                                     double eps) {
  std::vector<double> stats(size_t(2 * groups));
  const int64_t cg = channels / groups;
  for (int g = 0; g < groups; ++g) {
    double s = 0;
    for (int64_t i = 0; i < rows; ++i)
      for (int64_t c = g * cg; c < (g + 1) * cg; ++c) s += x[size_t(i * channels + c)];
    const double n = double(rows * cg), mean = s / n;
    double v = 0;
    for (int64_t i = 0; i < rows; ++i)
      for (int64_t c = g * cg; c < (g + 1) * cg; ++c)
        v += (x[size_t(i * channels + c)] - mean) * (x[size_t(i * channels + c)] - mean);
    stats[size_t(2 * g)] = mean;
    stats[size_t(2 * g + 1)] = 1.0 / std::sqrt(v / n + eps);
  }
  return stats;
}

std::vector<double> group_norm(const std::vector<double>& x, int64_t rows, int64_t channels, int groups,
                               const std::vector<double>& gamma, const std::vector<double>& beta,
                               double eps) {
  std::vector<double> y(x.size());
  const std::vector<double> stats = group_norm_stats(x, rows, channels, groups, eps);
  const int64_t cg = channels / groups;
  for (int g = 0; g < groups; ++g) {
    const double mean = stats[size_t(2 * g)], rstd = stats[size_t(2 * g + 1)];
    for (int64_t i = 0; i < rows; ++i)
      for (int64_t c = g * cg; c < (g + 1) * cg; ++c) {
        const size_t at = size_t(i * channels + c);
        y[at] = (x[at] - mean) * rstd * gamma[size_t(c)] + beta[size_t(c)];
      }
  }
  return y;
}

}  // namespace uniplane::ref
