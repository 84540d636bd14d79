// Double-precision references for engine/ops/batch_norm (x is m x c, channels last), forward only: the op
// harness checks the backward against central differences of the training forward.
#pragma once

#include <cstdint>
#include <vector>

namespace uniplane::ref {

struct BatchNormForward {
  std::vector<double> y, mean, var;  // var: biased (what the normalisation uses)
};

BatchNormForward batch_norm_train(const std::vector<double>& x, int64_t m, int64_t c,
                                  const std::vector<double>& gamma, const std::vector<double>& beta,
                                  double eps);
std::vector<double> batch_norm_eval(const std::vector<double>& x, int64_t m, int64_t c,
                                    const std::vector<double>& gamma, const std::vector<double>& beta,
                                    const std::vector<double>& mean, const std::vector<double>& var,
                                    double eps);

}  // namespace uniplane::ref
