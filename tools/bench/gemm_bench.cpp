#include "tools/bench/gemm_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "engine/ops/elementwise.h"
#include "engine/ops/gemm.h"
#include "engine/tensor.h"
#include "engine/vk/context.h"
#include "engine/vk/profiler.h"
#include "tools/bench/bench_util.h"
#include "tools/bench/gemm_peer.h"

namespace uniplane::bench {

namespace {

std::vector<float> random_matrix(int64_t rows, int64_t cols, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> v(size_t(rows * cols));
  for (float& x : v) x = u(rng);
  return v;
}

// Rows [r0, r1) of op(A) as the stored operand of a chunk: rows of A, or columns of A^T (K x M).
std::vector<float> a_chunk(const std::vector<float>& a, int64_t m, int64_t k, bool trans_a, int64_t r0,
                           int64_t r1) {
  if (!trans_a) return {a.begin() + r0 * k, a.begin() + r1 * k};
  std::vector<float> out(size_t((r1 - r0) * k));
  for (int64_t kk = 0; kk < k; ++kk)
    for (int64_t r = r0; r < r1; ++r) out[size_t(kk * (r1 - r0) + (r - r0))] = a[size_t(kk * m + r)];
  return out;
}

}  // namespace

ops::GemmTile parse_gemm_tile(const std::string& text) {
  unsigned rows = 0, cols = 0, ku = 0;
  char tail = 0;
  const std::string rule = "bench gemm: --tile '" + text + "' must be ROWSxCOLSxKU, ";
  if (std::sscanf(text.c_str(), "%ux%ux%u%c", &rows, &cols, &ku, &tail) != 3)
    throw Error(rule + "three numbers separated by 'x' (e.g. 32x32x8)");
  if (rows == 0 || rows % 8 != 0 || cols == 0 || cols % 8 != 0 || ku == 0 || ku % 4 != 0 || rows > 64 ||
      cols > 64 || ku > 32)
    throw Error(rule + "rows and columns multiples of 8 up to 64, KU a multiple of 4 up to 32");
  return {rows / 8, cols / 8, ku};
}

int run_gemm_bench(vk::Context& ctx, const GemmBenchOptions& o, std::ostream& out) {
  if (o.m < 1 || o.n < 1 || o.k < 1 || o.repeats < 1)
    throw Error("bench gemm: M, N, K and --repeats must be >= 1");
  if (!ctx.profiler()) throw Error("bench gemm: the context needs profiling on for kernel timestamps");
  const int64_t m = o.m, n = o.n, k = o.k;
  const double flops = 2.0 * double(m) * double(n) * double(k);
  const auto a = random_matrix(o.trans_a ? k : m, o.trans_a ? m : k, 1);
  const auto b = random_matrix(o.trans_b ? n : k, o.trans_b ? k : n, 2);

  // Tensors are limited to one storage-buffer binding: split M when A or C is larger (each chunk is an
  // ops::gemm call in the same command buffer).
  const uint64_t limit = ctx.caps().max_storage_buffer_range;
  const int64_t row_bytes = 4 * std::max(k, n);
  int64_t rows_per_chunk = std::max<int64_t>(1, int64_t(limit) / row_bytes);
  const int64_t chunks = (m + rows_per_chunk - 1) / rows_per_chunk;
  rows_per_chunk = (m + chunks - 1) / chunks;  // even chunks
  if (4 * uint64_t(k) * uint64_t(n) > limit)
    throw Error("bench gemm: B (" + std::to_string(k) + "x" + std::to_string(n) + ") exceeds one binding");
  Tensor tb = Tensor::from(ctx, o.trans_b ? Shape{n, k} : Shape{k, n}, b, "B");
  std::vector<Tensor> ta, tc;
  for (int64_t r0 = 0; r0 < m; r0 += rows_per_chunk) {
    const int64_t r1 = std::min(m, r0 + rows_per_chunk);
    ta.push_back(Tensor::from(ctx, o.trans_a ? Shape{k, r1 - r0} : Shape{r1 - r0, k},
                              a_chunk(a, m, k, o.trans_a, r0, r1), "A"));
    tc.push_back(Tensor::empty(ctx, {r1 - r0, n}, DType::f32, "C"));
  }
  ops::GemmOptions g;
  g.trans_a = o.trans_a;
  g.trans_b = o.trans_b;
  g.path = o.path;
  g.tile = o.tile;

  auto run_once = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    vk::Recorder rec(ctx);
    for (size_t i = 0; i < ta.size(); ++i) ops::gemm(rec, ta[i], tb, tc[i], g);
    rec.submit_and_wait();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  // An elementwise copy (y = 1 x + 0) of as many floats as a packed operand holds, timed first so the
  // profile keeps the GEMM's dispatches.
  const int64_t copy_count = std::max(m, n) * k;
  const ProfiledTiming copy = [&] {
    const Tensor src =
        Tensor::from(ctx, {copy_count}, std::vector<float>(size_t(copy_count), 1.0f), "copy.src");
    const Tensor dst = Tensor::empty(ctx, {copy_count}, DType::f32, "copy.dst");
    return time_profiled(ctx, o.repeats, [&] {
      vk::Recorder rec(ctx);
      ops::scale_shift(rec, src, dst, 1.0f, 0.0f);
      rec.submit_and_wait();
    });
  }();
  run_once();  // warm-up: pipeline compilation, first-touch of memory
  ctx.profiler()->clear();
  std::vector<double> wall;
  for (int r = 0; r < o.repeats; ++r) wall.push_back(run_once());
  // Device time per repeat (one submission each), split into kernel and packing.
  std::map<uint64_t, std::pair<double, double>> per_submission;  // kernel ms, pack ms
  std::map<std::string, std::vector<double>> pack_ms_by_shape;   // each pack dispatch: operand, shape
  std::map<std::string, double> pack_bytes;
  for (const vk::ProfiledDispatch& e : ctx.profiler()->events()) {
    auto& [kernel_ms, pack_ms] = per_submission[e.submission];
    (e.name == "gemm" ? kernel_ms : pack_ms) += e.ms();
    if (e.name == "gemm_pack") {
      pack_ms_by_shape[e.shape].push_back(e.ms());
      pack_bytes[e.shape] = e.bytes;
    }
  }
  std::vector<double> kernel_s, pack_s;
  for (const auto& [sub, t] : per_submission) {
    kernel_s.push_back(t.first * 1e-3);
    pack_s.push_back(t.second * 1e-3);
  }

  std::vector<float> c;
  for (const Tensor& t : tc) {
    const auto part = t.download<float>();
    c.insert(c.end(), part.begin(), part.end());
  }
  const PeerGemmResult peer = eigen_gemm(m, n, k, a, b, o.trans_a, o.trans_b, o.repeats, o.peer_threads);
  const double err = max_relative_error(c, peer.c);

  const double t_wall = median(wall), t_kernel = median(kernel_s), t_pack = median(pack_s),
               t_peer = median(peer.seconds);
  const double gf_wall = flops / t_wall * 1e-9, gf_kernel = flops / t_kernel * 1e-9,
               gf_peer = flops / t_peer * 1e-9;
  out << "gemm " << m << "x" << n << "x" << k << " " << (o.trans_a ? "t" : "n") << (o.trans_b ? "t" : "n")
      << " (M x N x K, op(A) op(B)) on " << ctx.caps().name << ", kernel '"
      << (o.path == ops::GemmPath::automatic ? "" : "forced: ")
      << ops::gemm_describe(ctx, m, n, k, o.path, o.tile) << "', " << ta.size() << " call(s), median of "
      << o.repeats << " repeats\n";
  out << "  shader, pack + kernel (wall, submit to fence): " << fmt("%8.3f", t_wall * 1e3) << " ms  "
      << fmt("%7.1f", gf_wall) << " GFLOP/s\n";
  out << "  shader, kernel only (GPU timestamps):          " << fmt("%8.3f", t_kernel * 1e3) << " ms  "
      << fmt("%7.1f", gf_kernel) << " GFLOP/s   (packing " << fmt("%.3f", t_pack * 1e3) << " ms)\n";
  for (const auto& [shape, ms] : pack_ms_by_shape) {
    const double t = median(ms);
    out << "    pack " << shape << ": " << fmt("%.3f", t) << " ms  "
        << fmt("%.2f", pack_bytes[shape] / (t * 1e6)) << " GB/s (read + write)\n";
  }
  out << "    elementwise copy of " << copy_count
      << " floats (the floor for a pack of max(M, N) x K): " << fmt("%.3f", copy.gpu_ms) << " ms  "
      << fmt("%.2f", copy.bytes / (copy.gpu_ms * 1e6)) << " GB/s\n";
  out << "  Eigen float GEMM (-O3 -march=native, OpenMP " << peer.threads
      << " threads): " << fmt("%8.3f", t_peer * 1e3) << " ms  " << fmt("%7.1f", gf_peer) << " GFLOP/s\n";
  out << "  ratio shader / Eigen: " << fmt("%.3f", gf_wall / gf_peer) << " (kernel only "
      << fmt("%.3f", gf_kernel / gf_peer) << ")\n";
  out << "  max |C - C_eigen| / max |C_eigen| = " << fmt("%.2e", err) << "\n";
  const double tolerance = 1e-7 * double(k) + 1e-6;  // float rounding grows with K
  if (!(err <= tolerance)) {
    out << "  MISMATCH: above " << fmt("%.1e", tolerance) << "\n";
    return 1;
  }
  return 0;
}

}  // namespace uniplane::bench
