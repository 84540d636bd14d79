#include "host/refine/multiview_consistency.h"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>

namespace uniplane::host {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

}  // namespace

namespace {

// 1 where every pixel within `r` (a square window) has the same id as the centre: off the planes'
// edges, where the blur mixes a plane's colours with its neighbour's and the rasterized boundary is
// least exact. Separable: rows first, then columns of row-uniform pixels.
std::vector<uint8_t> interior(const std::vector<int32_t>& id, int64_t W, int64_t H, int64_t r) {
  std::vector<uint8_t> row(id.size(), 0), out(id.size(), 0);
  for (int64_t y = 0; y < H; ++y)
    for (int64_t x = 0; x < W; ++x) {
      const int32_t c = id[size_t(y * W + x)];
      bool same = x >= r && x + r < W;
      for (int64_t k = -r; same && k <= r; ++k) same = id[size_t(y * W + x + k)] == c;
      row[size_t(y * W + x)] = same;
    }
  for (int64_t y = r; y + r < H; ++y)
    for (int64_t x = 0; x < W; ++x) {
      const int32_t c = id[size_t(y * W + x)];
      bool same = true;
      for (int64_t k = -r; same && k <= r; ++k)
        same = row[size_t((y + k) * W + x)] && id[size_t((y + k) * W + x)] == c;
      out[size_t(y * W + x)] = same;
    }
  return out;
}

}  // namespace

struct MultiViewConsistency::Sample {
  int32_t plane = 0;
  double den = 0;
  Vector3d dir, X, Y;
  double colour[3], du[3], dw[3], target[3];
};

MultiViewConsistency::MultiViewConsistency(const RefineViews& views, const MultiViewOptions& options)
    : views_(&views), options_(options), blurred_(views.images) {
  const int H = int(views.height), W = int(views.width);
  if (options.blur_px > 0)
    for (int64_t v = 0; v < views.views(); ++v) {
      cv::Mat img(H, W, CV_32FC3, &blurred_[size_t(v * H * W * 3)]);
      cv::GaussianBlur(img, img, cv::Size(0, 0), options.blur_px);
    }
}

MultiViewConsistency::ViewIds MultiViewConsistency::view_ids(std::vector<int32_t> id) const {
  ViewIds out;
  out.interior = interior(id, views_->width, views_->height, options_.edge_margin_px);
  out.id = std::move(id);
  return out;
}

MultiViewConsistency::Term MultiViewConsistency::evaluate(int a, int b, const std::vector<int32_t>& front_id,
                                                          const PlaneParams& p,
                                                          const std::vector<int32_t>* partner_id,
                                                          const std::vector<double>* frame) const {
  const ViewIds ia = view_ids(front_id);
  if (!partner_id) return evaluate(a, b, ia, p, nullptr, frame);
  const ViewIds ib = view_ids(*partner_id);
  return evaluate(a, b, ia, p, &ib, frame);
}

MultiViewConsistency::Term MultiViewConsistency::evaluate(int a, int b, const ViewIds& ia,
                                                          const PlaneParams& p, const ViewIds* ib,
                                                          const std::vector<double>* frame) const {
  const RefineViews& v = *views_;
  const int64_t H = v.height, W = v.width, P = p.planes();
  Term out;
  out.dnormals.assign(size_t(3 * P), 0.0f);
  out.doffsets.assign(size_t(P), 0.0f);
  const float* ka = &v.intrinsics[size_t(4 * a)];
  const float* kb = &v.intrinsics[size_t(4 * b)];
  const float* ma = &v.poses[size_t(16 * a)];
  const float* mb = &v.poses[size_t(16 * b)];
  Matrix3d Ra, Rb;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Ra(r, c) = ma[4 * r + c], Rb(r, c) = mb[4 * r + c];
  const Vector3d oa(ma[3], ma[7], ma[11]), ob(mb[3], mb[7], mb[11]);
  const Matrix3d Rbt = Rb.transpose();
  const size_t per = size_t(H * W * 3);
  const float* Ia = &blurred_[per * size_t(a)];
  const float* Ib = &blurred_[per * size_t(b)];
  // Only pixels off the planes' edges in both views.
  const std::vector<int32_t>& front_id = ia.id;
  const std::vector<uint8_t>& inside_a = ia.interior;
  // First pass: every pixel of a that lands inside b, with b's bilinear colour and its image gradient.
  std::vector<Sample> samples;
  samples.reserve(size_t(H * W));
  for (int64_t y = 0; y < H; ++y)
    for (int64_t x = 0; x < W; ++x) {
      const int32_t i = front_id[size_t(y * W + x)];
      if (i < 0 || i >= P || !inside_a[size_t(y * W + x)]) continue;
      const Vector3d n(p.normals[size_t(3 * i)], p.normals[size_t(3 * i + 1)], p.normals[size_t(3 * i + 2)]);
      const double d = p.offsets[size_t(i)];
      const Vector3d dir = Ra * Vector3d((double(x) - ka[2]) / ka[0], (double(y) - ka[3]) / ka[1], 1.0);
      const double den = n.dot(dir);
      if (std::abs(den) < 1e-6) continue;
      const double t = -(n.dot(oa) + d) / den;
      if (t <= 1e-3) continue;
      Sample s;
      s.plane = i;
      s.den = den;
      s.dir = dir;
      s.X = oa + t * dir;
      s.Y = Rbt * (s.X - ob);
      if (s.Y.z() <= 1e-3) continue;
      const double u = kb[0] * s.Y.x() / s.Y.z() + kb[2], w = kb[1] * s.Y.y() / s.Y.z() + kb[3];
      if (u < 0 || w < 0 || u >= double(W - 1) || w >= double(H - 1)) continue;
      const int64_t u0 = int64_t(u), w0 = int64_t(w);
      // Occluded in b (its nearest pixel shows another plane): no evidence about plane i.
      if (ib) {
        const size_t at = size_t(int64_t(w + 0.5) * W + int64_t(u + 0.5));
        if (ib->id[at] != i || !ib->interior[at]) continue;
      }
      const double fu = u - double(u0), fw = w - double(w0);
      const float* c00 = &Ib[size_t((w0 * W + u0) * 3)];
      const float* c10 = c00 + 3;
      const float* c01 = c00 + 3 * W;
      const float* c11 = c01 + 3;
      const float* ca = &Ia[size_t((y * W + x) * 3)];
      for (int ch = 0; ch < 3; ++ch) {
        s.colour[ch] =
            (1 - fw) * ((1 - fu) * c00[ch] + fu * c10[ch]) + fw * ((1 - fu) * c01[ch] + fu * c11[ch]);
        s.du[ch] = (1 - fw) * (c10[ch] - c00[ch]) + fw * (c11[ch] - c01[ch]);
        s.dw[ch] = (1 - fu) * (c01[ch] - c00[ch]) + fu * (c11[ch] - c10[ch]);
        s.target[ch] = ca[ch];
      }
      samples.push_back(s);
    }
  // The per-channel gain that best maps b's colours onto a's: frames differ in exposure and white
  // balance, and without it the warp is pulled toward whatever brightness difference the pair has. The
  // gain is the least-squares minimiser, so the loss's total derivative in (n, d) is its partial one.
  std::array<double, 3> gain{1, 1, 1};
  if (options_.compensate_exposure) {
    std::array<double, 3> num{}, den{};
    for (const Sample& s : samples)
      for (int ch = 0; ch < 3; ++ch)
        num[ch] += s.colour[ch] * s.target[ch], den[ch] += s.colour[ch] * s.colour[ch];
    for (int ch = 0; ch < 3; ++ch)
      if (den[ch] > 0) gain[ch] = num[ch] / den[ch];
  }
  out.gain = gain;
  std::vector<double> gn(size_t(3 * P), 0.0), gd(size_t(P), 0.0);
  if (frame) {
    out.jtj.assign(size_t(9 * P), 0.0);
    out.jtr.assign(size_t(3 * P), 0.0);
    out.plane_loss.assign(size_t(P), 0.0);
    out.plane_pixels.assign(size_t(P), 0);
  }
  double sum = 0;
  for (const Sample& s : samples) {
    double r[3], r2 = 0;
    for (int ch = 0; ch < 3; ++ch) {
      r[ch] = gain[ch] * s.colour[ch] - s.target[ch];
      r2 += r[ch] * r[ch];
    }
    // Cauchy's ρ(r²) = σ² log(1 + r² / σ²): quadratic near zero, and a misaligned pixel keeps a slope
    // (a hard cut would drop exactly the pixels that say which way to move) while occluders and clutter
    // weigh little.
    const double s2 = options_.robust_scale, weight = 1 / (1 + r2 / s2);
    const double rho = s2 * std::log1p(r2 / s2);
    sum += rho;
    ++out.pixels;
    if (frame) {
      out.plane_loss[size_t(s.plane)] += rho;
      ++out.plane_pixels[size_t(s.plane)];
    }
    // dρ/d(u, w) of this pixel, then through the projection and the hit.
    double gu = 0, gw = 0;
    for (int ch = 0; ch < 3; ++ch) {
      gu += weight * 2 * r[ch] * gain[ch] * s.du[ch];
      gw += weight * 2 * r[ch] * gain[ch] * s.dw[ch];
    }
    const Vector3d& Y = s.Y;
    // d(u, w)/dt along the ray: the chain Y = Rbᵀ (X - ob), X = oa + t dir.
    const Vector3d dY = Rbt * s.dir;
    const double dudt = kb[0] * (dY.x() * Y.z() - Y.x() * dY.z()) / (Y.z() * Y.z());
    const double dwdt = kb[1] * (dY.y() * Y.z() - Y.y() * dY.z()) / (Y.z() * Y.z());
    // t = -(n·oa + d) / (n·dir): dt/dd = -1 / den, dt/dn = -X / den.
    const double gt = gu * dudt + gw * dwdt;
    gd[size_t(s.plane)] += -gt / s.den;
    for (int j = 0; j < 3; ++j) gn[size_t(3 * s.plane + j)] += -gt * s.X[j] / s.den;
    if (frame) {
      // dr_c/d(n, d) = s_c (X, 1) with s_c = (dr_c/dt) dt/dd; d = h - n·c, so in (α, β, γ) it is s_c v.
      const size_t i = size_t(s.plane);
      const double* f = &(*frame)[9 * i];
      const Vector3d c(f[0], f[1], f[2]), dna(f[3], f[4], f[5]), dnb(f[6], f[7], f[8]);
      const Vector3d v(dna.dot(s.X - c), dnb.dot(s.X - c), 1.0);
      double ss = 0, sr = 0;
      for (int ch = 0; ch < 3; ++ch) {
        const double sc = -gain[ch] * (s.du[ch] * dudt + s.dw[ch] * dwdt) / s.den;
        ss += sc * sc;
        sr += sc * r[ch];
      }
      for (int j = 0; j < 3; ++j) {
        out.jtr[3 * i + size_t(j)] += weight * sr * v[j];
        for (int k = 0; k < 3; ++k) out.jtj[9 * i + size_t(3 * j + k)] += weight * ss * v[j] * v[k];
      }
    }
  }
  const double count = double(std::max<int64_t>(1, out.pixels) * 3);
  out.loss = sum / count;
  for (size_t k = 0; k < gn.size(); ++k) out.dnormals[k] = float(gn[k] / count);
  for (size_t k = 0; k < gd.size(); ++k) out.doffsets[k] = float(gd[k] / count);
  return out;
}

}  // namespace uniplane::host
