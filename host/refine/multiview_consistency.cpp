#include "host/refine/multiview_consistency.h"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace uniplane::host {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

}  // namespace

MultiViewConsistency::MultiViewConsistency(const RefineViews& views, const MultiViewOptions& options)
    : views_(&views), options_(options), blurred_(views.images) {
  const int H = int(views.height), W = int(views.width);
  if (options.blur_px > 0)
    for (int64_t v = 0; v < views.views(); ++v) {
      cv::Mat img(H, W, CV_32FC3, &blurred_[size_t(v * H * W * 3)]);
      cv::GaussianBlur(img, img, cv::Size(0, 0), options.blur_px);
    }
}

MultiViewConsistency::Term MultiViewConsistency::evaluate(int a, int b, const std::vector<int32_t>& front_id,
                                                          const PlaneParams& p) const {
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
  std::vector<double> gn(size_t(3 * P), 0.0), gd(size_t(P), 0.0);
  double sum = 0;
  for (int64_t y = 0; y < H; ++y)
    for (int64_t x = 0; x < W; ++x) {
      const int32_t i = front_id[size_t(y * W + x)];
      if (i < 0 || i >= P) continue;
      const Vector3d n(p.normals[size_t(3 * i)], p.normals[size_t(3 * i + 1)], p.normals[size_t(3 * i + 2)]);
      const double d = p.offsets[size_t(i)];
      const Vector3d dir = Ra * Vector3d((double(x) - ka[2]) / ka[0], (double(y) - ka[3]) / ka[1], 1.0);
      const double den = n.dot(dir);
      if (std::abs(den) < 1e-6) continue;
      const double t = -(n.dot(oa) + d) / den;
      if (t <= 1e-3) continue;
      const Vector3d X = oa + t * dir;
      const Vector3d Y = Rbt * (X - ob);
      if (Y.z() <= 1e-3) continue;
      const double u = kb[0] * Y.x() / Y.z() + kb[2], w = kb[1] * Y.y() / Y.z() + kb[3];
      if (u < 0 || w < 0 || u >= double(W - 1) || w >= double(H - 1)) continue;
      // Bilinear colour of view b at (u, w) and its derivatives in u and w.
      const int64_t u0 = int64_t(u), w0 = int64_t(w);
      const double fu = u - double(u0), fw = w - double(w0);
      const float* c00 = &Ib[size_t((w0 * W + u0) * 3)];
      const float* c10 = c00 + 3;
      const float* c01 = c00 + 3 * W;
      const float* c11 = c01 + 3;
      const float* ca = &Ia[size_t((y * W + x) * 3)];
      double r[3], du[3], dw[3], r2 = 0;
      for (int ch = 0; ch < 3; ++ch) {
        const double col =
            (1 - fw) * ((1 - fu) * c00[ch] + fu * c10[ch]) + fw * ((1 - fu) * c01[ch] + fu * c11[ch]);
        du[ch] = (1 - fw) * (c10[ch] - c00[ch]) + fw * (c11[ch] - c01[ch]);
        dw[ch] = (1 - fu) * (c01[ch] - c00[ch]) + fu * (c11[ch] - c10[ch]);
        r[ch] = col - ca[ch];
        r2 += r[ch] * r[ch];
      }
      if (r2 > options_.truncate) continue;
      sum += r2;
      ++out.pixels;
      // dL/d(u, w) of this pixel's r², then through the projection and the hit.
      double gu = 0, gw = 0;
      for (int ch = 0; ch < 3; ++ch) {
        gu += 2 * r[ch] * du[ch];
        gw += 2 * r[ch] * dw[ch];
      }
      const Vector3d gY(gu * kb[0] / Y.z(), gw * kb[1] / Y.z(),
                        -(gu * kb[0] * Y.x() + gw * kb[1] * Y.y()) / (Y.z() * Y.z()));
      const Vector3d gX = Rb * gY;  // Y = Rbᵀ (X - ob)
      // X = oa + t dir, t = -(n·oa + d) / (n·dir): dt/dd = -1 / den, dt/dn = -X / den.
      const double gt = gX.dot(dir);
      gd[size_t(i)] += -gt / den;
      for (int j = 0; j < 3; ++j) gn[size_t(3 * i + j)] += -gt * X[j] / den;
    }
  const double count = double(std::max<int64_t>(1, out.pixels) * 3);
  out.loss = sum / count;
  for (size_t k = 0; k < gn.size(); ++k) out.dnormals[k] = float(gn[k] / count);
  for (size_t k = 0; k < gd.size(); ++k) out.doffsets[k] = float(gd[k] / count);
  return out;
}

}  // namespace uniplane::host
