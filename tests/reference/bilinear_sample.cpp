#include "tests/reference/bilinear_sample.h"

#include <algorithm>
#include <cmath>

namespace uniplane::ref {

namespace {

// The footprint of one point: false when no tap can contribute.
struct Footprint {
  int64_t x0 = 0, y0 = 0;
  double fx = 0, fy = 0;
};

bool footprint(const BilinearShape& s, double x, double y, Footprint& f) {
  if (std::isnan(x) || std::isnan(y)) return false;
  if (s.border) {
    x = std::clamp(x, 0.0, double(s.w - 1));
    y = std::clamp(y, 0.0, double(s.h - 1));
  } else if (!(x > -1 && y > -1 && x < double(s.w) && y < double(s.h))) {
    return false;
  }
  f.x0 = int64_t(std::floor(x));
  f.y0 = int64_t(std::floor(y));
  f.fx = x - double(f.x0);
  f.fy = y - double(f.y0);
  return true;
}

// Index of tap (x, y) of image n, channel 0, or -1 outside the image.
int64_t tap(const BilinearShape& s, int64_t n, int64_t x, int64_t y) {
  if (x < 0 || y < 0 || x >= s.w || y >= s.h) return -1;
  return ((n * s.h + y) * s.w + x) * s.c;
}

double weight(const Footprint& f, int dx, int dy) {
  return (dx ? f.fx : 1 - f.fx) * (dy ? f.fy : 1 - f.fy);
}

}  // namespace

std::vector<double> bilinear_sample(const BilinearShape& s, const std::vector<double>& image,
                                    const std::vector<double>& points) {
  std::vector<double> out(size_t(s.n * s.p * s.c), 0.0);
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t p = 0; p < s.p; ++p) {
      const int64_t e = n * s.p + p;
      Footprint f;
      if (!footprint(s, points[size_t(2 * e)], points[size_t(2 * e + 1)], f)) continue;
      for (int d = 0; d < 4; ++d) {
        const int64_t t = tap(s, n, f.x0 + (d & 1), f.y0 + (d >> 1));
        if (t < 0) continue;
        const double w = weight(f, d & 1, d >> 1);
        for (int64_t c = 0; c < s.c; ++c) out[size_t(e * s.c + c)] += w * image[size_t(t + c)];
      }
    }
  return out;
}

std::vector<double> bilinear_valid(const BilinearShape& s, const std::vector<double>& points) {
  std::vector<double> v(size_t(s.n * s.p));
  for (size_t e = 0; e < v.size(); ++e) {
    const double x = points[2 * e], y = points[2 * e + 1];
    v[e] = (x >= 0 && y >= 0 && x <= double(s.w - 1) && y <= double(s.h - 1)) ? 1.0 : 0.0;
  }
  return v;
}

std::vector<double> bilinear_sample_grad_image(const BilinearShape& s, const std::vector<double>& points,
                                               const std::vector<double>& grad_out) {
  std::vector<double> g(size_t(s.n * s.h * s.w * s.c), 0.0);
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t p = 0; p < s.p; ++p) {
      const int64_t e = n * s.p + p;
      Footprint f;
      if (!footprint(s, points[size_t(2 * e)], points[size_t(2 * e + 1)], f)) continue;
      for (int d = 0; d < 4; ++d) {
        const int64_t t = tap(s, n, f.x0 + (d & 1), f.y0 + (d >> 1));
        if (t < 0) continue;
        const double w = weight(f, d & 1, d >> 1);
        for (int64_t c = 0; c < s.c; ++c) g[size_t(t + c)] += w * grad_out[size_t(e * s.c + c)];
      }
    }
  return g;
}

std::vector<double> bilinear_sample_grad_points(const BilinearShape& s, const std::vector<double>& image,
                                                const std::vector<double>& points,
                                                const std::vector<double>& grad_out) {
  std::vector<double> g(size_t(s.n * s.p * 2), 0.0);
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t p = 0; p < s.p; ++p) {
      const int64_t e = n * s.p + p;
      const double x = points[size_t(2 * e)], y = points[size_t(2 * e + 1)];
      Footprint f;
      if (!footprint(s, x, y, f)) continue;
      const auto value = [&](int dx, int dy, int64_t c) {
        const int64_t t = tap(s, n, f.x0 + dx, f.y0 + dy);
        return t < 0 ? 0.0 : image[size_t(t + c)];
      };
      double gx = 0, gy = 0;
      for (int64_t c = 0; c < s.c; ++c) {
        const double go = grad_out[size_t(e * s.c + c)];
        const double v00 = value(0, 0, c), v10 = value(1, 0, c), v01 = value(0, 1, c), v11 = value(1, 1, c);
        gx += go * ((1 - f.fy) * (v10 - v00) + f.fy * (v11 - v01));
        gy += go * ((1 - f.fx) * (v01 - v00) + f.fx * (v11 - v10));
      }
      if (s.border && (x < 0 || x > double(s.w - 1))) gx = 0;
      if (s.border && (y < 0 || y > double(s.h - 1))) gy = 0;
      g[size_t(2 * e)] = gx;
      g[size_t(2 * e + 1)] = gy;
    }
  return g;
}

}  // namespace uniplane::ref
