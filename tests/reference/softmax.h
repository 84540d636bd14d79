// Double-precision references for engine/ops/softmax.h, on row-major (rows, cols) arrays.
#pragma once

#include <cstdint>
#include <vector>

namespace uniplane::ref {

// y[r, :] = exp(x[r, :] - max_j x[r, j]) / sum_j exp(x[r, j] - max_j x[r, j]).
std::vector<double> softmax_rows(const std::vector<float>& x, int64_t rows, int64_t cols);
std::vector<double> softmax_rows(const std::vector<double>& x, int64_t rows, int64_t cols);
// dx[r, :] = y[r, :] * (dy[r, :] - sum_j dy[r, j] y[r, j]).
std::vector<double> softmax_rows_backward(const std::vector<float>& y, const std::vector<float>& dy,
                                          int64_t rows, int64_t cols);

}  // namespace uniplane::ref
