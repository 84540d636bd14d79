#include "tests/reference/backproject.h"

#include <algorithm>
#include <cmath>

namespace uniplane::ref {

namespace {

struct Sample {
  bool valid = false, ambiguous = false;
  double u = 0, v = 0, z = 0;
};

Sample project(const BackprojectInput& in, const std::array<int32_t, 4>& c, int view, double margin) {
  const auto& T = in.cameras[size_t(view)].world_to_camera;
  const auto& K = in.cameras[size_t(view)].K;
  double p[3], q[3], r[3];
  for (size_t a = 0; a < 3; ++a) p[a] = in.grid.origin[a] + c[a] * in.grid.voxel_size;
  for (int i = 0; i < 3; ++i)
    q[i] = T[size_t(4 * i)] * p[0] + T[size_t(4 * i + 1)] * p[1] + T[size_t(4 * i + 2)] * p[2] +
           T[size_t(4 * i + 3)];
  for (int i = 0; i < 3; ++i)
    r[i] = K[size_t(3 * i)] * q[0] + K[size_t(3 * i + 1)] * q[1] + K[size_t(3 * i + 2)] * q[2];
  Sample s;
  s.z = r[2];
  if (std::abs(s.z) < 1e-9) s.ambiguous = true;
  if (!(s.z > 0)) return s;
  s.u = r[0] / s.z;
  s.v = r[1] / s.z;
  const double W1 = in.width - 1, H1 = in.height - 1;
  const std::array<double, 4> b = in.valid_box.value_or(std::array<double, 4>{0, 0, W1, H1});
  s.valid = s.u >= b[0] && s.u <= b[2] && s.v >= b[1] && s.v <= b[3];
  auto near = [margin](double x, double edge) { return std::abs(x - edge) < margin; };
  const bool u_in = s.u > b[0] - margin && s.u < b[2] + margin;
  const bool v_in = s.v > b[1] - margin && s.v < b[3] + margin;
  if ((u_in && v_in) && (near(s.u, b[0]) || near(s.u, b[2]) || near(s.v, b[1]) || near(s.v, b[3])))
    s.ambiguous = true;
  // Inside the box, the sample point is clamped to the texel-centre span (border padding).
  s.u = std::clamp(s.u, 0.0, W1);
  s.v = std::clamp(s.v, 0.0, H1);
  return s;
}

size_t feature_index(const BackprojectInput& in, int view, int y, int x, int ch) {
  return ((size_t(view) * size_t(in.height) + size_t(y)) * size_t(in.width) + size_t(x)) *
             size_t(in.channels) +
         size_t(ch);
}

// The 4 bilinear taps of a sample: texel (x, y) and weight; taps outside the map have weight 0.
struct Tap {
  int x, y;
  double w;
};
std::array<Tap, 4> taps(const BackprojectInput& in, const Sample& s) {
  const int x0 = int(std::floor(s.u)), y0 = int(std::floor(s.v));
  const double fx = s.u - x0, fy = s.v - y0;
  std::array<Tap, 4> t{Tap{x0, y0, (1 - fx) * (1 - fy)}, Tap{x0 + 1, y0, fx * (1 - fy)},
                       Tap{x0, y0 + 1, (1 - fx) * fy}, Tap{x0 + 1, y0 + 1, fx * fy}};
  for (Tap& tap : t)
    if (tap.x >= in.width || tap.y >= in.height) tap = Tap{0, 0, 0};
  return t;
}

double sample(const BackprojectInput& in, const Sample& s, int view, int ch) {
  double r = 0;
  for (const Tap& t : taps(in, s)) r += t.w * in.features[feature_index(in, view, t.y, t.x, ch)];
  return r;
}

}  // namespace

BackprojectOutput backproject(const BackprojectInput& in, double margin_px) {
  const size_t N = in.coords.size(), C = size_t(in.channels);
  BackprojectOutput out;
  out.mean.assign(N * C, 0);
  out.std.assign(N * C, 0);
  out.var.assign(N * C, 0);
  out.depth.assign(N, 0);
  out.count.assign(N, 0);
  out.ambiguous.assign(N, 0);
  std::vector<double> zbar(N, 0);
  for (size_t n = 0; n < N; ++n) {
    std::vector<double> sum(C, 0), sum2(C, 0);
    double zsum = 0;
    int k = 0;
    for (int v = 0; v < in.views; ++v) {
      const Sample s = project(in, in.coords[n], v, margin_px);
      if (s.ambiguous) out.ambiguous[n] = 1;
      if (!s.valid) continue;
      ++k;
      zsum += s.z;
      for (size_t c = 0; c < C; ++c) {
        const double f = sample(in, s, v, int(c));
        sum[c] += f;
        sum2[c] += f * f;
      }
    }
    out.count[n] = k;
    if (k == 0) continue;
    zbar[n] = zsum / k;
    for (size_t c = 0; c < C; ++c) {
      const double m = sum[c] / k;
      out.mean[n * C + c] = m;
      out.var[n * C + c] = std::max(sum2[c] / k - m * m, 0.0);
      out.std[n * C + c] = std::sqrt(out.var[n * C + c] + in.eps);
    }
  }
  double zs = 0;
  int zn = 0;
  for (double z : zbar)
    if (z > 0) zs += z, ++zn;
  const double zm = zn > 0 ? zs / zn : 0;
  double sq = 0;
  for (double z : zbar)
    if (z > 0) sq += (z - zm) * (z - zm);
  for (size_t n = 0; n < N; ++n) out.depth[n] = zbar[n] > 0 ? (zbar[n] - zm) / (std::sqrt(sq) + 1e-5) : 0;
  return out;
}

std::vector<double> backproject_backward(const BackprojectInput& in, const std::vector<double>& grad_mean,
                                         const std::vector<double>& grad_std) {
  const BackprojectOutput f = backproject(in, 0);
  const size_t C = size_t(in.channels);
  std::vector<double> grad(in.features.size(), 0);
  for (size_t n = 0; n < in.coords.size(); ++n) {
    const int k = f.count[n];
    if (k == 0) continue;
    for (int v = 0; v < in.views; ++v) {
      const Sample s = project(in, in.coords[n], v, 0);
      if (!s.valid) continue;
      for (size_t c = 0; c < C; ++c) {
        const double m = f.mean[n * C + c], sd = f.std[n * C + c];
        const double var = f.var[n * C + c];
        // dstd/ds = (s - m) / (k · std) where var > 0; the clamp max(var, 0) has zero slope below.
        const double dstd = var > 0 ? (sample(in, s, v, int(c)) - m) / (k * sd) : 0;
        const double g = grad_mean[n * C + c] / k + grad_std[n * C + c] * dstd;
        for (const Tap& t : taps(in, s)) grad[feature_index(in, v, t.y, t.x, int(c))] += t.w * g;
      }
    }
  }
  return grad;
}

double backproject_loss(const BackprojectInput& in, const std::vector<double>& grad_mean,
                        const std::vector<double>& grad_std) {
  const BackprojectOutput f = backproject(in, 0);
  double L = 0;
  for (size_t i = 0; i < f.mean.size(); ++i) L += grad_mean[i] * f.mean[i] + grad_std[i] * f.std[i];
  return L;
}

}  // namespace uniplane::ref
