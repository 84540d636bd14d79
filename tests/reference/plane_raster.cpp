#include "tests/reference/plane_raster.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace uniplane::ref {

namespace {

using Eigen::Vector3d;

Vector3d vec3(const std::vector<double>& v, int64_t i) {
  return {v[size_t(3 * i)], v[size_t(3 * i + 1)], v[size_t(3 * i + 2)]};
}

// Bilinear in the polar texture of plane i (engine/ops/plane_raster.h).
Vector3d texture_colour(const RasterScene& s, int64_t i, double theta, double r) {
  const double two_pi = 2 * std::numbers::pi;
  const double st = theta * double(s.tex_t) / two_pi, ft = std::floor(st), wt = st - ft;
  const int64_t t0 = ((int64_t(ft) % s.tex_t) + s.tex_t) % s.tex_t, t1 = (t0 + 1) % s.tex_t;
  const double last = double(s.tex_r - 1);
  const double extent = s.tex_r > 1 ? s.texture_radius[size_t(i)] : 0.0;
  const double sr = (s.tex_r > 1 && extent > 0) ? r * last / extent : last;
  int64_t j0 = s.tex_r - 1;
  double wr = 0;
  if (sr < last) {
    j0 = int64_t(std::floor(sr));
    wr = sr - double(j0);
  }
  const int64_t j1 = std::min(j0 + 1, s.tex_r - 1);
  const auto texel = [&](int64_t t, int64_t j) { return vec3(s.colours, (i * s.tex_t + t) * s.tex_r + j); };
  return (1 - wr) * ((1 - wt) * texel(t0, j0) + wt * texel(t1, j0)) +
         wr * ((1 - wt) * texel(t0, j1) + wt * texel(t1, j1));
}

struct Hit {
  double t;
  int64_t plane;
};

}  // namespace

RasterImage plane_raster(const RasterScene& s, double alpha_margin, double depth_margin) {
  const int64_t pixels = s.views * s.height * s.width;
  RasterImage out;
  out.colour.assign(size_t(3 * pixels), 0.0);
  out.depth.assign(size_t(pixels), 0.0);
  out.front_id.assign(size_t(pixels), -1);
  out.ambiguous.assign(size_t(pixels), 0);
  out.covering.assign(size_t(pixels), 0);
  out.front_cos.assign(size_t(pixels), 1.0);
  const double two_pi = 2 * std::numbers::pi;
  std::vector<Hit> hits;
  for (int64_t pix = 0; pix < pixels; ++pix) {
    const int64_t view = pix / (s.height * s.width), rem = pix % (s.height * s.width);
    const int64_t y = rem / s.width, x = rem % s.width;
    const double* k = &s.intrinsics[size_t(4 * view)];
    const double* m = &s.poses[size_t(16 * view)];
    const Vector3d dc((double(x) - k[2]) / k[0], (double(y) - k[3]) / k[1], 1.0);
    const Vector3d dir(m[0] * dc.x() + m[1] * dc.y() + m[2] * dc.z(),
                       m[4] * dc.x() + m[5] * dc.y() + m[6] * dc.z(),
                       m[8] * dc.x() + m[9] * dc.y() + m[10] * dc.z());
    const Vector3d o(m[3], m[7], m[11]);
    hits.clear();
    for (int64_t i = 0; i < s.planes; ++i) {
      const Vector3d n = vec3(s.normals, i);
      const double den = n.dot(dir);
      if (std::abs(den) <= s.parallel_eps * n.norm() * dir.norm()) continue;
      const double t = -(n.dot(o) + s.offsets[size_t(i)]) / den;
      if (t > s.near) hits.push_back({t, i});
    }
    std::stable_sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.t < b.t; });
    Vector3d c = Vector3d::Zero();
    double trans = 1;
    bool ambiguous = false;
    std::vector<double> alphas;
    std::vector<Vector3d> colours;
    for (size_t h = 0; h < hits.size(); ++h) {
      const int64_t i = hits[h].plane;
      const Vector3d n = vec3(s.normals, i), u = vec3(s.axes, i), v = n.cross(u);
      const Vector3d q = o + hits[h].t * dir - vec3(s.centres, i);
      const double a = q.dot(u), b = q.dot(v), r = std::hypot(a, b);
      double theta = std::atan2(b, a);
      if (theta < 0) theta += two_pi;
      const double sb = theta * double(s.bins) / two_pi, f = std::floor(sb), w = sb - f;
      const int64_t k0 = ((int64_t(f) % s.bins) + s.bins) % s.bins, k1 = (k0 + 1) % s.bins;
      const double rb = (1 - w) * s.radii[size_t(i * s.bins + k0)] + w * s.radii[size_t(i * s.bins + k1)];
      const double sig = 1 / (1 + std::exp(-(rb - r) / s.tau));
      const double alpha = std::max(sig - kRasterAlphaFloor, 0.0) / (1 - kRasterAlphaFloor);
      alphas.push_back(alpha);
      colours.push_back(texture_colour(s, i, theta, r));
      if (s.depth_softness <= 0) c += trans * alpha * colours.back();
      trans *= 1 - alpha;
      if (h + 1 < hits.size() && hits[h + 1].t - hits[h].t <= depth_margin * hits[h].t) ambiguous = true;
      if (alpha > 0.5) ++out.covering[size_t(pix)];
      if (out.front_id[size_t(pix)] < 0) {
        if (std::abs(alpha - 0.5) < alpha_margin) ambiguous = true;
        if (alpha > 0.5) {
          out.front_id[size_t(pix)] = int(i);
          out.depth[size_t(pix)] = hits[h].t;
          out.front_cos[size_t(pix)] = std::abs(n.dot(dir)) / (n.norm() * dir.norm());
        }
      }
    }
    if (s.depth_softness > 0)
      for (size_t k = 0; k < hits.size(); ++k) {
        double tk = 1;
        for (size_t j = 0; j < hits.size(); ++j)
          if (j != k) tk *= 1 - alphas[j] / (1 + std::exp(-(hits[k].t - hits[j].t) / s.depth_softness));
        c += tk * alphas[k] * colours[k];
      }
    c += trans * Vector3d(s.background[0], s.background[1], s.background[2]);
    for (int j = 0; j < 3; ++j) out.colour[size_t(3 * pix + j)] = c[j];
    out.ambiguous[size_t(pix)] = ambiguous ? 1 : 0;
  }
  return out;
}

}  // namespace uniplane::ref
