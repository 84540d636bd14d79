// Double-precision references for shaders/loss (forward only: the tests check the backward shaders
// against central finite differences of these).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace uniplane::ref {

double mse(const std::vector<double>& x, const std::vector<double>& t);
double bce_with_logits(const std::vector<double>& x, const std::vector<double>& t, double pos_weight);
// x: rows x classes; targets outside [0, classes) are ignored; w empty: all ones.
double softmax_cross_entropy(const std::vector<double>& x, const std::vector<int32_t>& target,
                             int64_t classes, const std::vector<double>& w);
double dice(const std::vector<double>& x, const std::vector<double>& t, int64_t rows, bool from_logits,
            double smooth);
// mean_r 1 − |c_r| (absolute) or 1 − c_r of rows x cols vectors, c_r = x·t / (max(|x|, eps) max(|t|, eps)).
double cosine_distance(const std::vector<double>& x, const std::vector<double>& t, int64_t rows,
                       bool absolute, double eps);

// Central differences (h) of f at x, for every element.
template <typename F>
std::vector<double> central_difference(const std::vector<double>& x, double h, F f) {
  std::vector<double> g(x.size());
  std::vector<double> xp = x;
  for (size_t i = 0; i < x.size(); ++i) {
    xp[i] = x[i] + h;
    const double fp = f(xp);
    xp[i] = x[i] - h;
    const double fm = f(xp);
    xp[i] = x[i];
    g[i] = (fp - fm) / (2 * h);
  }
  return g;
}

// Central differences (h) of loss(), which reads v in place (a closure over it, or a device copy it
// uploads), at the elements `at` of v (every element when empty), in that order; v is left as it was.
template <typename T, typename F>
std::vector<double> central_difference_in_place(std::vector<T>& v, double h, F loss,
                                                const std::vector<size_t>& at = {}) {
  std::vector<double> g;
  const size_t count = at.empty() ? v.size() : at.size();
  for (size_t k = 0; k < count; ++k) {
    const size_t i = at.empty() ? k : at[k];
    const T keep = v[i];
    v[i] = T(double(keep) + h);
    const double fp = loss();
    v[i] = T(double(keep) - h);
    const double fm = loss();
    v[i] = keep;
    g.push_back((fp - fm) / (2 * h));
  }
  return g;
}

}  // namespace uniplane::ref
