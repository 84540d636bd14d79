// Double-precision reference for engine/ops/layer_norm.h: the forward, and the analytic backward (checked
// against central differences of the forward in tests/layer_norm_test.cpp).
#pragma once

#include <cstdint>
#include <vector>

namespace uniplane::ref {

struct LayerNormRef {
  std::vector<double> y;           // rows x C
  std::vector<double> mean, rstd;  // rows
};
// v: rows x C (x, or x + residual), gamma and beta: C values.
LayerNormRef layer_norm(const std::vector<double>& v, int64_t rows, int64_t c,
                        const std::vector<double>& gamma, const std::vector<double>& beta, double eps);

struct LayerNormBackwardRef {
  std::vector<double> dv;  // rows x C: the gradient of x (and of the residual)
  std::vector<double> dgamma, dbeta;
};
LayerNormBackwardRef layer_norm_backward(const std::vector<double>& v, int64_t rows, int64_t c,
                                         const std::vector<double>& gamma, const std::vector<double>& dy,
                                         double eps);

// a + b elementwise.
std::vector<double> add(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace uniplane::ref
