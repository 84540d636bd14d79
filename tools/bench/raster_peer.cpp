#include "tools/bench/raster_peer.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace uniplane::bench {

namespace {

struct Vec3 {
  float x, y, z;
};
inline Vec3 at(const std::vector<float>& v, int64_t i) {
  return {v[size_t(3 * i)], v[size_t(3 * i + 1)], v[size_t(3 * i + 2)]};
}
inline float dot(Vec3 a, Vec3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float norm(Vec3 a) {
  return std::sqrt(dot(a, a));
}

}  // namespace

PeerRasterResult cpu_raster(const PeerRasterProblem& p, int repeats, int threads) {
  PeerRasterResult r;
  r.threads = threads;
  const int64_t hw = p.height * p.width, pixels = p.views * hw, P = p.planes, K = p.bins;
  r.colour.assign(size_t(3 * pixels), 0.0f);
  constexpr float kTwoPi = 6.283185307179586f, kAlphaFloor = 1e-6f, kCullZ = 13.815509557963773f;
  // The op's cull: a hit farther than max_k radii + kCullZ·τ from the centre has α = 0 exactly.
  std::vector<float> limit(static_cast<size_t>(P));
  for (int64_t i = 0; i < P; ++i) {
    float m = (*p.radii)[size_t(i * K)];
    for (int64_t k = 1; k < K; ++k) m = std::max(m, (*p.radii)[size_t(i * K + k)]);
    limit[size_t(i)] = std::max(m + kCullZ * p.tau, 0.0f);
  }
  for (int rep = 0; rep <= repeats; ++rep) {  // repeat 0 is the warm-up
    const auto t0 = std::chrono::steady_clock::now();
    float* out = r.colour.data();
#pragma omp parallel num_threads(threads)
    {
      std::vector<float> ts(static_cast<size_t>(P));
      std::vector<int64_t> ids(static_cast<size_t>(P));
#pragma omp for schedule(static)
      for (int64_t pix = 0; pix < pixels; ++pix) {
        const int64_t view = pix / hw, rem = pix % hw, y = rem / p.width, x = rem % p.width;
        const float* k = &(*p.intrinsics)[size_t(4 * view)];
        const float* m = &(*p.poses)[size_t(16 * view)];
        const Vec3 dc{(float(x) - k[2]) / k[0], (float(y) - k[3]) / k[1], 1.0f};
        const Vec3 dir{m[0] * dc.x + m[1] * dc.y + m[2] * dc.z, m[4] * dc.x + m[5] * dc.y + m[6] * dc.z,
                       m[8] * dc.x + m[9] * dc.y + m[10] * dc.z};
        const Vec3 o{m[3], m[7], m[11]};
        int64_t count = 0;
        for (int64_t i = 0; i < P; ++i) {
          const Vec3 n = at(*p.normals, i);
          const float den = dot(n, dir);
          if (std::abs(den) <= p.parallel_eps * norm(n) * norm(dir)) continue;
          const float t = -(dot(n, o) + (*p.offsets)[size_t(i)]) / den;
          if (!(t > p.near)) continue;
          const Vec3 u = at(*p.axes, i), c = at(*p.centres, i);
          const Vec3 q{o.x + t * dir.x - c.x, o.y + t * dir.y - c.y, o.z + t * dir.z - c.z};
          const float a = dot(q, u), b = dot(q, cross(n, u)), lim = limit[size_t(i)];
          if (a * a + b * b >= lim * lim) continue;
          int64_t j = count;
          while (j > 0 && ts[size_t(j - 1)] > t) {
            ts[size_t(j)] = ts[size_t(j - 1)];
            ids[size_t(j)] = ids[size_t(j - 1)];
            --j;
          }
          ts[size_t(j)] = t;
          ids[size_t(j)] = i;
          ++count;
        }
        float cr = 0, cg = 0, cb = 0, trans = 1;
        for (int64_t h = 0; h < count; ++h) {
          const int64_t i = ids[size_t(h)];
          const Vec3 n = at(*p.normals, i), u = at(*p.axes, i), v = cross(n, u), c = at(*p.centres, i);
          const float t = ts[size_t(h)];
          const Vec3 q{o.x + t * dir.x - c.x, o.y + t * dir.y - c.y, o.z + t * dir.z - c.z};
          const float a = dot(q, u), b = dot(q, v), rr = std::sqrt(a * a + b * b);
          float theta = std::atan2(b, a);
          if (theta < 0) theta += kTwoPi;
          const float s = theta * float(K) / kTwoPi, f = std::floor(s), w = s - f;
          const int64_t k0 = ((int64_t(f) % K) + K) % K, k1 = (k0 + 1) % K;
          const float* rad = &(*p.radii)[size_t(i * K)];
          const float rb = (1 - w) * rad[k0] + w * rad[k1];
          const float sig = 1.0f / (1.0f + std::exp(-(rb - rr) / p.tau));
          const float alpha = std::max(sig - kAlphaFloor, 0.0f) / (1.0f - kAlphaFloor);
          const Vec3 col = at(*p.colours, i);
          cr += trans * alpha * col.x;
          cg += trans * alpha * col.y;
          cb += trans * alpha * col.z;
          trans *= 1 - alpha;
        }
        out[3 * pix] = cr + trans * p.background[0];
        out[3 * pix + 1] = cg + trans * p.background[1];
        out[3 * pix + 2] = cb + trans * p.background[2];
      }
    }
    if (rep > 0)
      r.forward_seconds.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return r;
}

}  // namespace uniplane::bench
