// Elementwise comparison of a float result with a double reference: |got - want| <= atol + rtol |want|.
// Reports the first few failures and the worst error, so a failing test says where and by how much.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace uniplane::ref {

inline ::testing::AssertionResult all_close(const std::vector<float>& got, const std::vector<double>& want,
                                            double atol, double rtol) {
  if (got.size() != want.size())
    return ::testing::AssertionFailure() << "size " << got.size() << " vs reference " << want.size();
  size_t bad = 0;
  double worst = 0;
  size_t worst_i = 0;
  std::string first;
  for (size_t i = 0; i < got.size(); ++i) {
    const double err = std::abs(double(got[i]) - want[i]);
    const double tol = atol + rtol * std::abs(want[i]);
    // NaN anywhere (in the result or the reference) is a failure too.
    if (!(err <= tol)) {
      if (bad < 5)
        first +=
            " [" + std::to_string(i) + "] got " + std::to_string(got[i]) + " want " + std::to_string(want[i]);
      ++bad;
    }
    if (err > worst || (std::isnan(err) && !std::isnan(worst))) {
      worst = err;
      worst_i = i;
    }
  }
  if (bad == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << bad << " of " << got.size() << " elements outside atol " << atol << " + rtol " << rtol << ":"
         << first << "; worst error " << worst << " at " << worst_i;
}

// A gradient written with accumulate = true onto `base` against the one written without, plus the base.
inline ::testing::AssertionResult accumulated_onto(const std::vector<float>& accumulated,
                                                   const std::vector<float>& plain,
                                                   const std::vector<float>& base, double tol = 1e-6) {
  if (plain.size() != base.size())
    return ::testing::AssertionFailure() << "size " << plain.size() << " vs base " << base.size();
  std::vector<double> want(base.size());
  for (size_t i = 0; i < want.size(); ++i) want[i] = double(plain[i]) + double(base[i]);
  return all_close(accumulated, want, tol, tol);
}

}  // namespace uniplane::ref
