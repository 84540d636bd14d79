#include "tests/reference/losses.h"

#include <algorithm>
#include <cmath>

namespace uniplane::ref {

namespace {
double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}
}  // namespace

double mse(const std::vector<double>& x, const std::vector<double>& t) {
  double s = 0;
  for (size_t i = 0; i < x.size(); ++i) s += (x[i] - t[i]) * (x[i] - t[i]);
  return s / double(x.size());
}

// The textbook form -[pw t log s + (1 - t) log(1 - s)], with log s and log(1 - s) by log1p so that it
// stays finite in double for the test's |x| <= 30.
double bce_with_logits(const std::vector<double>& x, const std::vector<double>& t, double pos_weight) {
  double s = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double log_s = -std::log1p(std::exp(-x[i]));   // log sigmoid(x)
    const double log_1ms = -std::log1p(std::exp(x[i]));  // log(1 - sigmoid(x))
    s -= pos_weight * t[i] * log_s + (1 - t[i]) * log_1ms;
  }
  return s / double(x.size());
}

double softmax_cross_entropy(const std::vector<double>& x, const std::vector<int32_t>& target,
                             int64_t classes, const std::vector<double>& w) {
  double loss = 0, weight = 0;
  for (size_t r = 0; r < target.size(); ++r) {
    const int32_t y = target[r];
    if (y < 0 || y >= classes) continue;
    const double* row = x.data() + r * size_t(classes);
    const double m = *std::max_element(row, row + classes);
    double s = 0;
    for (int64_t c = 0; c < classes; ++c) s += std::exp(row[c] - m);
    const double wr = w.empty() ? 1.0 : w[size_t(y)];
    loss += wr * (m + std::log(s) - row[y]);
    weight += wr;
  }
  return weight > 0 ? loss / weight : 0.0;
}

double dice(const std::vector<double>& x, const std::vector<double>& t, int64_t rows, bool from_logits,
            double smooth) {
  const size_t n = x.size() / size_t(rows);
  double loss = 0;
  for (int64_t r = 0; r < rows; ++r) {
    double inter = 0, sum = 0;
    for (size_t j = 0; j < n; ++j) {
      const size_t i = size_t(r) * n + j;
      const double q = from_logits ? sigmoid(x[i]) : x[i];
      inter += q * t[i];
      sum += q + t[i];
    }
    loss += 1 - (2 * inter + smooth) / (sum + smooth);
  }
  return loss / double(rows);
}

double cosine_distance(const std::vector<double>& x, const std::vector<double>& t, int64_t rows,
                       bool absolute, double eps) {
  const size_t cols = x.size() / size_t(rows);
  double loss = 0;
  for (int64_t r = 0; r < rows; ++r) {
    double xt = 0, xx = 0, tt = 0;
    for (size_t j = 0; j < cols; ++j) {
      const size_t i = size_t(r) * cols + j;
      xt += x[i] * t[i];
      xx += x[i] * x[i];
      tt += t[i] * t[i];
    }
    const double c = xt / (std::max(std::sqrt(xx), eps) * std::max(std::sqrt(tt), eps));
    loss += 1 - (absolute ? std::abs(c) : c);
  }
  return loss / double(rows);
}

}  // namespace uniplane::ref
