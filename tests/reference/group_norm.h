// Double-precision reference for engine/ops/group_norm: x (rows, C), groups of C / groups channels,
// y = (x - mean_g) / sqrt(var_g + eps) * gamma_c + beta_c with the biased variance over rows x group.
#pragma once

#include <cstdint>
#include <vector>

namespace uniplane::ref {

// (groups, 2): each group's mean and 1 / sqrt(var + eps), as ops::group_norm_forward's stats.
std::vector<double> group_norm_stats(const std::vector<double>& x, int64_t rows, int64_t channels, int groups,
                                     double eps);
std::vector<double> group_norm(const std::vector<double>& x, int64_t rows, int64_t channels, int groups,
                               const std::vector<double>& gamma, const std::vector<double>& beta, double eps);

}  // namespace uniplane::ref
