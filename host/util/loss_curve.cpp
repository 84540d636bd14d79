#include "host/util/loss_curve.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "engine/util/error.h"
#include "host/util/atomic_file.h"

namespace uniplane::host {

void LossCurve::add(int64_t s, std::vector<double> l, double learning_rate, double ms) {
  if (l.size() != loss_names.size())
    throw Error("loss curve: " + std::to_string(l.size()) + " losses for " +
                std::to_string(loss_names.size()) + " names");
  step.push_back(s);
  losses.push_back(std::move(l));
  lr.push_back(learning_rate);
  step_ms.push_back(ms);
}

void write_loss_curve_csv(const std::string& path, const LossCurve& c) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "step";
    for (const std::string& n : c.loss_names) out << "," << n;
    out << ",lr,step_ms\n";
    char buf[64];
    for (size_t i = 0; i < c.step.size(); ++i) {
      out << c.step[i];
      for (double v : c.losses[i]) {
        std::snprintf(buf, sizeof buf, ",%.9g", v);
        out << buf;
      }
      std::snprintf(buf, sizeof buf, ",%.9g,%.4f\n", c.lr[i], c.step_ms[i]);
      out << buf;
    }
  });
}

LossCurve read_loss_curve_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the loss curve");
  std::string line;
  if (!std::getline(in, line)) throw Error(path + ": empty loss curve (no header)");
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) header.push_back(cell);
  }
  if (header.size() < 3 || header.front() != "step" || header[header.size() - 2] != "lr" ||
      header.back() != "step_ms")
    throw Error(path + ": not a loss curve (header must be step,<losses...>,lr,step_ms)");
  LossCurve c;
  c.loss_names.assign(header.begin() + 1, header.end() - 2);
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      try {
        v.push_back(std::stod(cell));
      } catch (const std::exception&) {
        v.push_back(std::nan(""));
      }
    }
    if (v.size() != header.size())
      throw Error(path + ": row " + std::to_string(row) + " has " + std::to_string(v.size()) +
                  " cells, the header " + std::to_string(header.size()));
    // The step is a whole number an int64 holds (a cast of nan, inf or 1e300 would be undefined).
    if (!(v[0] == std::floor(v[0]) && std::abs(v[0]) < 9.2e18))
      throw Error(path + ": row " + std::to_string(row) + " has the step '" + line.substr(0, line.find(',')) +
                  "', not an integer");
    c.add(int64_t(v[0]), std::vector<double>(v.begin() + 1, v.end() - 2), v[v.size() - 2], v.back());
  }
  return c;
}

namespace {
std::string fmt(const char* f, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
}  // namespace

void write_loss_curve_png(const std::string& path, const LossCurve& c, const std::string& title) {
  if (c.step.empty()) throw Error(path + ": no steps to plot");
  const int W = 960, H = 540, left = 80, right = 80, top = 50, bottom = 60;
  const int pw = W - left - right, ph = H - top - bottom;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  // Log10 range of the finite, positive losses, widened to whole decades.
  double lo = 1e300, hi = -1e300;
  for (const auto& row : c.losses)
    for (double v : row)
      if (std::isfinite(v) && v > 0) lo = std::min(lo, std::log10(v)), hi = std::max(hi, std::log10(v));
  if (lo > hi) lo = -1, hi = 0;
  lo = std::floor(lo), hi = std::ceil(hi);
  if (hi <= lo) hi = lo + 1;
  double lr_max = 0;
  for (double v : c.lr) lr_max = std::max(lr_max, v);
  const bool show_lr = lr_max > 0;  // a curve without learning rates (validation metrics) has no lr axis
  if (!show_lr) lr_max = 1;
  const double s0 = double(c.step.front()), s1 = std::max(double(c.step.back()), s0 + 1);
  auto px = [&](double s) { return left + int(std::lround((s - s0) / (s1 - s0) * pw)); };
  auto py = [&](double l10) { return top + int(std::lround((hi - l10) / (hi - lo) * ph)); };
  auto py_lr = [&](double v) { return top + int(std::lround((1 - v / lr_max) * ph)); };
  const cv::Scalar axis(0, 0, 0), grid(225, 225, 225), lr_color(150, 150, 150);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  for (double d = lo; d <= hi + 1e-9; d += 1) {
    cv::line(img, {left, py(d)}, {left + pw, py(d)}, grid, 1);
    cv::putText(img, fmt("1e%.0f", d), {8, py(d) + 5}, font, 0.45, axis, 1, cv::LINE_AA);
  }
  for (int k = 0; k <= 4; ++k) {
    const double s = s0 + (s1 - s0) * k / 4.0;
    cv::putText(img, fmt("%.0f", s), {px(s) - 12, top + ph + 20}, font, 0.45, axis, 1, cv::LINE_AA);
    const double v = lr_max * k / 4.0;
    if (show_lr)
      cv::putText(img, fmt("%.2g", v), {left + pw + 6, py_lr(v) + 5}, font, 0.45, lr_color, 1, cv::LINE_AA);
  }
  cv::rectangle(img, {left, top}, {left + pw, top + ph}, axis, 1);
  cv::putText(img, "step", {left + pw / 2 - 15, H - 15}, font, 0.5, axis, 1, cv::LINE_AA);
  cv::putText(img, "loss (log)", {8, top - 15}, font, 0.5, axis, 1, cv::LINE_AA);
  if (show_lr) cv::putText(img, "lr", {left + pw + 6, top - 15}, font, 0.5, lr_color, 1, cv::LINE_AA);
  cv::putText(img, title, {left + 80, top - 15}, font, 0.55, axis, 1, cv::LINE_AA);
  // Learning rate (grey), then each loss on top.
  for (size_t i = 1; show_lr && i < c.step.size(); ++i)
    cv::line(img, {px(double(c.step[i - 1])), py_lr(c.lr[i - 1])}, {px(double(c.step[i])), py_lr(c.lr[i])},
             lr_color, 1, cv::LINE_AA);
  const cv::Scalar colors[] = {{180, 90, 20}, {30, 30, 200}, {40, 150, 40}, {160, 40, 160},
                               {0, 140, 220}, {120, 120, 0}, {90, 60, 30},  {200, 0, 120}};
  // Per-step losses are noisy (one fragment per step): long curves are drawn thin and pale, with a
  // centred moving average over about 2 % of the steps on top, so the trend is readable.
  const size_t n = c.step.size();
  const size_t half = n > 100 ? n / 100 : 0;
  for (size_t k = 0; k < c.loss_names.size(); ++k) {
    const cv::Scalar col = colors[k % 8];
    cv::Scalar pale = col;
    if (half > 0)
      for (int ch = 0; ch < 3; ++ch) pale[ch] = (col[ch] + 3 * 255.0) / 4;
    std::vector<double> smooth(n, std::nan(""));
    for (size_t i = 0; i < n; ++i) {
      double sum = 0;
      int count = 0;
      for (size_t j = i > half ? i - half : 0; j <= std::min(n - 1, i + half); ++j)
        if (c.losses[j][k] > 0 && std::isfinite(c.losses[j][k])) sum += c.losses[j][k], ++count;
      if (count > 0) smooth[i] = sum / count;
    }
    const auto polyline = [&](const auto& value, const cv::Scalar& colour, int width) {
      for (size_t i = 1; i < n; ++i) {
        const double a = value(i - 1), b = value(i);
        if (!(a > 0 && b > 0 && std::isfinite(a) && std::isfinite(b))) continue;
        cv::line(img, {px(double(c.step[i - 1])), py(std::log10(a))},
                 {px(double(c.step[i])), py(std::log10(b))}, colour, width, cv::LINE_AA);
      }
    };
    polyline([&](size_t i) { return c.losses[i][k]; }, pale, half > 0 ? 1 : 2);
    if (half > 0) polyline([&](size_t i) { return smooth[i]; }, col, 2);
  }
  for (size_t k = 0; k < c.loss_names.size(); ++k)
    cv::putText(img, c.loss_names[k] + " (last " + fmt("%.3g", c.losses.back()[k]) + ")",
                {left + pw - 260, top + 20 + 20 * int(k)}, font, 0.5, colors[k % 8], 1, cv::LINE_AA);
  // Single points (one validation so far) get a dot each, so the plot is never blank.
  if (c.step.size() == 1)
    for (size_t k = 0; k < c.loss_names.size(); ++k) {
      const double v = c.losses[0][k];
      if (v > 0 && std::isfinite(v))
        cv::circle(img, {px(double(c.step[0])), py(std::log10(v))}, 4, colors[k % 8], -1, cv::LINE_AA);
    }
  std::vector<uchar> png;
  if (!cv::imencode(".png", img, png)) throw Error(path + ": PNG encoding failed");
  write_file_atomically(path, std::string(png.begin(), png.end()), true);
}

}  // namespace uniplane::host
