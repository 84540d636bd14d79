// Double-precision references for the row ops of engine/nn/functional_rows.h (forward only: the tests
// check the backwards against central finite differences of these).
#pragma once

#include <cstdint>
#include <vector>

namespace uniplane::ref {

// y (R, C) = src[rows[i], :], src row-major with C columns.
std::vector<double> gather_rows(const std::vector<double>& src, int64_t cols,
                                const std::vector<int32_t>& rows);
// [a; b]: the rows of a, then those of b (both row-major with the same row length).
std::vector<double> concat_rows(const std::vector<double>& a, const std::vector<double>& b);
// y (M, N) = a (M, K) b (N, K)^T.
std::vector<double> matmul_nt(const std::vector<double>& a, const std::vector<double>& b, int64_t m,
                              int64_t n, int64_t k);

}  // namespace uniplane::ref
