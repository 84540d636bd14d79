#include "tools/bench/bilinear_peer.h"

#include <omp.h>

#include <chrono>
#include <cmath>

namespace uniplane::bench {

namespace {

struct Taps {
  int64_t idx[4];  // channel-0 offsets of the 4 taps, -1 outside the image
  float w[4];
  float fx, fy;
};

// Zeros padding, align_corners=True frame (texel i at coordinate i). False: no tap contributes.
inline bool taps_of(const PeerBilinearProblem& p, int64_t n, float x, float y, Taps& t) {
  if (!(x > -1.0f && y > -1.0f && x < float(p.w) && y < float(p.h))) return false;
  const float x0f = std::floor(x), y0f = std::floor(y);
  const int64_t x0 = int64_t(x0f), y0 = int64_t(y0f);
  t.fx = x - x0f;
  t.fy = y - y0f;
  for (int d = 0; d < 4; ++d) {
    const int64_t xx = x0 + (d & 1), yy = y0 + (d >> 1);
    t.idx[d] = (xx < 0 || yy < 0 || xx >= p.w || yy >= p.h) ? -1 : ((n * p.h + yy) * p.w + xx) * p.c;
    t.w[d] = ((d & 1) ? t.fx : 1 - t.fx) * ((d >> 1) ? t.fy : 1 - t.fy);
  }
  return true;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

PeerBilinearResult cpu_bilinear(const PeerBilinearProblem& p, int repeats, int threads) {
  PeerBilinearResult r;
  r.threads = threads;
  const int64_t samples = p.n * p.p, C = p.c, texels = p.n * p.h * p.w;
  const float* img = p.image->data();
  const float* pts = p.points->data();
  const float* go = p.grad_out->data();
  r.out.assign(size_t(samples * C), 0.0f);
  r.grad_image.assign(size_t(texels * C), 0.0f);
  r.grad_points.assign(size_t(samples * 2), 0.0f);
  std::vector<std::vector<float>> priv(size_t(threads), std::vector<float>(size_t(texels * C)));
  for (int rep = 0; rep <= repeats; ++rep) {  // repeat 0 is the warm-up
    auto t0 = std::chrono::steady_clock::now();
    float* out = r.out.data();
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int64_t e = 0; e < samples; ++e) {
      Taps t;
      float* o = out + e * C;
      for (int64_t c = 0; c < C; ++c) o[c] = 0;
      if (!taps_of(p, e / p.p, pts[2 * e], pts[2 * e + 1], t)) continue;
      for (int d = 0; d < 4; ++d) {
        if (t.idx[d] < 0) continue;
        const float* v = img + t.idx[d];
        for (int64_t c = 0; c < C; ++c) o[c] += t.w[d] * v[c];
      }
    }
    if (rep > 0) r.forward_seconds.push_back(seconds_since(t0));

    t0 = std::chrono::steady_clock::now();
    float* gp = r.grad_points.data();
#pragma omp parallel num_threads(threads)
    {
      float* mine = priv[size_t(omp_get_thread_num())].data();
      for (int64_t i = 0; i < texels * C; ++i) mine[i] = 0;
#pragma omp for schedule(static)
      for (int64_t e = 0; e < samples; ++e) {
        Taps t;
        gp[2 * e] = gp[2 * e + 1] = 0;
        if (!taps_of(p, e / p.p, pts[2 * e], pts[2 * e + 1], t)) continue;
        const float* g = go + e * C;
        float gx = 0, gy = 0;
        for (int64_t c = 0; c < C; ++c) {
          float v[4];
          for (int d = 0; d < 4; ++d) v[d] = t.idx[d] < 0 ? 0.0f : img[t.idx[d] + c];
          gx += g[c] * ((1 - t.fy) * (v[1] - v[0]) + t.fy * (v[3] - v[2]));
          gy += g[c] * ((1 - t.fx) * (v[2] - v[0]) + t.fx * (v[3] - v[1]));
        }
        gp[2 * e] = gx;
        gp[2 * e + 1] = gy;
        for (int d = 0; d < 4; ++d) {
          if (t.idx[d] < 0) continue;
          float* dst = mine + t.idx[d];
          for (int64_t c = 0; c < C; ++c) dst[c] += t.w[d] * g[c];
        }
      }
      // Sum the private images in thread order (implicit barrier above).
      float* gi = r.grad_image.data();
#pragma omp for schedule(static)
      for (int64_t i = 0; i < texels * C; ++i) {
        float s = 0;
        for (int th = 0; th < threads; ++th) s += priv[size_t(th)][size_t(i)];
        gi[i] = s;
      }
    }
    if (rep > 0) r.backward_seconds.push_back(seconds_since(t0));
  }
  return r;
}

}  // namespace uniplane::bench
