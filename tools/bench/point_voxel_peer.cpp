#include "tools/bench/point_voxel_peer.h"

#include <omp.h>

#include <chrono>

namespace uniplane::bench {

namespace {

// CSR lists: the entries of group g are idx[begin[g] .. begin[g + 1]).
struct Csr {
  std::vector<int64_t> begin;
  std::vector<int32_t> idx;   // point row
  std::vector<float> weight;  // its weight (1 for cells)
};

Csr transpose_corners(const PeerPointVoxelProblem& p) {
  Csr t;
  t.begin.assign(size_t(p.n_voxels + 1), 0);
  const int64_t n = p.n_points;
  for (int64_t e = 0; e < 8 * n; ++e)
    if ((*p.corner_rows)[size_t(e)] >= 0) ++t.begin[size_t((*p.corner_rows)[size_t(e)] + 1)];
  for (int64_t v = 0; v < p.n_voxels; ++v) t.begin[size_t(v + 1)] += t.begin[size_t(v)];
  t.idx.resize(size_t(t.begin.back()));
  t.weight.resize(t.idx.size());
  std::vector<int64_t> fill(t.begin.begin(), t.begin.end() - 1);
  for (int64_t e = 0; e < 8 * n; ++e) {
    const int32_t v = (*p.corner_rows)[size_t(e)];
    if (v < 0) continue;
    const size_t at = size_t(fill[size_t(v)]++);
    t.idx[at] = int32_t(e % n);
    t.weight[at] = (*p.corner_weights)[size_t(e)];
  }
  return t;
}

Csr cells(const PeerPointVoxelProblem& p) {
  Csr t;
  t.begin.assign(size_t(p.n_voxels + 1), 0);
  for (int32_t v : *p.cell_rows)
    if (v >= 0) ++t.begin[size_t(v + 1)];
  for (int64_t v = 0; v < p.n_voxels; ++v) t.begin[size_t(v + 1)] += t.begin[size_t(v)];
  t.idx.resize(size_t(t.begin.back()));
  std::vector<int64_t> fill(t.begin.begin(), t.begin.end() - 1);
  for (int64_t i = 0; i < p.n_points; ++i) {
    const int32_t v = (*p.cell_rows)[size_t(i)];
    if (v >= 0) t.idx[size_t(fill[size_t(v)]++)] = int32_t(i);
  }
  return t;
}

template <typename F>
double timed(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

PeerPointVoxelResult cpu_point_voxel(const PeerPointVoxelProblem& p, int repeats, int threads) {
  const Csr corners_t = transpose_corners(p), cell_t = cells(p);
  const int64_t n = p.n_points, m = p.n_voxels, ch = p.channels;
  PeerPointVoxelResult r;
  r.threads = threads;
  r.out[0].assign(size_t(n * ch), 0.0f);
  r.out[1].assign(size_t(m * ch), 0.0f);
  r.out[2].assign(size_t(m * ch), 0.0f);
  r.out[3].assign(size_t(n * ch), 0.0f);
  const float* vox = p.voxel->data();
  const float* pts = p.points->data();
  const float* gv = p.grad_voxels->data();
  const int32_t* rows = p.corner_rows->data();
  const float* ws = p.corner_weights->data();
  const int32_t* cell = p.cell_rows->data();
  const auto devox = [&] {
    float* out = r.out[0].data();
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int64_t i = 0; i < n; ++i) {
      float* o = out + i * ch;
      for (int64_t c = 0; c < ch; ++c) o[c] = 0;
      for (int64_t k = 0; k < 8; ++k) {
        const int32_t v = rows[k * n + i];
        if (v < 0) continue;
        const float w = ws[k * n + i];
        const float* x = vox + int64_t(v) * ch;
        for (int64_t c = 0; c < ch; ++c) o[c] += w * x[c];
      }
    }
  };
  const auto devox_back = [&] {
    float* out = r.out[1].data();
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int64_t v = 0; v < m; ++v) {
      float* o = out + v * ch;
      for (int64_t c = 0; c < ch; ++c) o[c] = 0;
      for (int64_t e = corners_t.begin[size_t(v)]; e < corners_t.begin[size_t(v + 1)]; ++e) {
        const float w = corners_t.weight[size_t(e)];
        const float* g = pts + int64_t(corners_t.idx[size_t(e)]) * ch;
        for (int64_t c = 0; c < ch; ++c) o[c] += w * g[c];
      }
    }
  };
  const auto vox_mean = [&] {
    float* out = r.out[2].data();
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int64_t v = 0; v < m; ++v) {
      float* o = out + v * ch;
      for (int64_t c = 0; c < ch; ++c) o[c] = 0;
      const int64_t b = cell_t.begin[size_t(v)], e = cell_t.begin[size_t(v + 1)];
      for (int64_t t = b; t < e; ++t) {
        const float* x = pts + int64_t(cell_t.idx[size_t(t)]) * ch;
        for (int64_t c = 0; c < ch; ++c) o[c] += x[c];
      }
      if (e > b)
        for (int64_t c = 0; c < ch; ++c) o[c] /= float(e - b);
    }
  };
  const auto vox_back = [&] {
    float* out = r.out[3].data();
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int64_t i = 0; i < n; ++i) {
      float* o = out + i * ch;
      const int32_t v = cell[i];
      if (v < 0) {
        for (int64_t c = 0; c < ch; ++c) o[c] = 0;
        continue;
      }
      const float inv = 1.0f / float(cell_t.begin[size_t(v + 1)] - cell_t.begin[size_t(v)]);
      const float* g = gv + int64_t(v) * ch;
      for (int64_t c = 0; c < ch; ++c) o[c] = g[c] * inv;
    }
  };
  auto run = [&](int pass) {
    switch (pass) {
      case 0:
        devox();
        break;
      case 1:
        devox_back();
        break;
      case 2:
        vox_mean();
        break;
      default:
        vox_back();
        break;
    }
  };
  for (int pass = 0; pass < 4; ++pass) {
    run(pass);  // warm-up
    for (int i = 0; i < repeats; ++i) r.seconds[pass].push_back(timed([&] { run(pass); }));
  }
  return r;
}

}  // namespace uniplane::bench
