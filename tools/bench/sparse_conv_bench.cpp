#include "tools/bench/sparse_conv_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "engine/ops/sparse_conv.h"
#include "engine/tensor.h"
#include "engine/vk/context.h"
#include "engine/vk/profiler.h"
#include "tools/bench/bench_util.h"
#include "tools/bench/gemm_peer.h"
#include "tools/bench/sparse_conv_peer.h"
#include "tools/bench/sparse_map_cpu.h"

namespace uniplane::bench {

namespace {

std::vector<float> random_values(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

// The six planes of an axis-aligned box room, one voxel thick, at unit stride (voxel units).
std::vector<VoxelCoord> box_room_voxels(const SparseBenchOptions& o) {
  const double v = o.voxel_cm / 100.0;
  const int nx = int(std::lround(o.room_x / v)), ny = int(std::lround(o.room_y / v)),
            nz = int(std::lround(o.room_z / v));
  std::vector<VoxelCoord> c;
  for (int x = 0; x < nx; ++x)
    for (int y = 0; y < ny; ++y) {
      c.push_back({x, y, 0});
      c.push_back({x, y, nz - 1});
    }
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < ny; ++y) {
      c.push_back({0, y, z});
      c.push_back({nx - 1, y, z});
    }
    for (int x = 0; x < nx; ++x) {
      c.push_back({x, 0, z});
      c.push_back({x, ny - 1, z});
    }
  }
  return sort_unique(std::move(c));
}

struct Timing {
  std::vector<double> wall_s, kernel_s;
  std::map<std::string, double> op_ms;  // device ms per op name, summed over the repeats
};

}  // namespace

int run_sparse_bench(vk::Context& ctx, const SparseBenchOptions& o, std::ostream& out) {
  if (o.voxel_cm <= 0 || o.cin < 1 || o.cout < 1 || o.repeats < 1)
    throw Error("bench sparse: --voxel-cm, --cin, --cout and --repeats must be positive");
  if (!ctx.profiler()) throw Error("bench sparse: the context needs profiling on for kernel timestamps");
  const auto coords = box_room_voxels(o);
  const auto t_map0 = std::chrono::steady_clock::now();
  const CpuKernelMap map = submanifold_map(coords, 1, 3);
  const double map_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_map0).count();
  const int64_t n = map.n_out, pairs = map.pairs();
  const double flops = 2.0 * double(pairs) * double(o.cin) * double(o.cout);
  // The rotation kernel runs an offset for a whole 16-row subgroup when any of its rows has a pair there.
  int64_t executed = 0;
  for (int k = 0; k < 27; ++k)
    for (int64_t b = 0; b < n; b += 16) {
      bool any = false;
      for (int64_t i = b; i < std::min(n, b + 16); ++i) any = any || map.nbr[size_t(k * n + i)] >= 0;
      executed += any ? 16 : 0;
    }

  const auto x = random_values(size_t(n * o.cin), 1), w = random_values(size_t(27 * o.cin * o.cout), 2),
             dz = random_values(size_t(n * o.cout), 3);
  const Tensor tx = Tensor::from(ctx, {n, o.cin}, x, "x"),
               tw = Tensor::from(ctx, {27, o.cin, o.cout}, w, "w"),
               tdz = Tensor::from(ctx, {n, o.cout}, dz, "dz");
  const Tensor nbr = Tensor::from(ctx, {27, n}, map.nbr, "nbr"),
               nbr_t = Tensor::from(ctx, {27, n}, map.nbr_t, "nbr_t");
  const Tensor ty = Tensor::empty(ctx, {n, o.cout}, DType::f32, "y"),
               tdx = Tensor::empty(ctx, {n, o.cin}, DType::f32, "dx"),
               tdw = Tensor::empty(ctx, {27, o.cin, o.cout}, DType::f32, "dw");

  // Each pass in its own submission, repeated; device time from the per-dispatch timestamps.
  const std::vector<std::pair<std::string, std::function<void(vk::Recorder&)>>> passes = {
      {"forward",
       [&](vk::Recorder& r) {
         ops::sparse_conv_forward(r, tx, tw, Tensor(), nbr, ops::Activation::none, ty);
       }},
      {"input grad",
       [&](vk::Recorder& r) {
         ops::sparse_conv_input_grad(r, tdz, tw, nbr_t, {tdx, false});
       }},
      {"weight grad",
       [&](vk::Recorder& r) {
         ops::sparse_conv_weight_grad(r, tx, tdz, nbr, {tdw, false});
       }},
  };
  std::vector<Timing> timing(passes.size());
  for (size_t p = 0; p < passes.size(); ++p) {
    const auto run_once = [&] {
      const auto t0 = std::chrono::steady_clock::now();
      vk::Recorder rec(ctx);
      passes[p].second(rec);
      rec.submit_and_wait();
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    run_once();  // warm-up: pipeline compilation, first touch of memory
    ctx.profiler()->clear();
    for (int r = 0; r < o.repeats; ++r) timing[p].wall_s.push_back(run_once());
    std::map<uint64_t, double> per_submission;
    for (const vk::ProfiledDispatch& e : ctx.profiler()->events()) {
      per_submission[e.submission] += e.ms() * 1e-3;
      timing[p].op_ms[e.name] += e.ms();
    }
    for (const auto& [sub, s] : per_submission) timing[p].kernel_s.push_back(s);
  }

  const PeerSparseProblem problem{27, n, n, o.cin, o.cout, &map.nbr, &x, &w, &dz};
  // On a loaded machine OpenMP's spinning threads can make 2 threads slower than 1: run both, compare with
  // the faster per pass.
  std::vector<PeerSparseResult> peers{eigen_sparse_conv(problem, o.repeats, o.peer_threads)};
  if (o.peer_threads > 1) peers.push_back(eigen_sparse_conv(problem, o.repeats, 1));
  const std::vector<float> shader_out[3] = {ty.download<float>(), tdx.download<float>(),
                                            tdw.download<float>()};
  out << "sparse conv: submanifold 3x3x3, " << o.cin << " -> " << o.cout << " channels, " << n << " voxels ("
      << fmt("%.1f", o.voxel_cm) << " cm, box room " << o.room_x << " x " << o.room_y << " x " << o.room_z
      << " m), " << pairs << " pairs (" << fmt("%.1f", double(pairs) / double(n)) << " per voxel), on "
      << ctx.caps().name << ", kernel '" << ops::sparse_conv_kernel_name(ctx) << "', median of " << o.repeats
      << " repeats\n";
  out << "  kernel map: CPU builder (tools/bench/sparse_map_cpu, exact-key hash), "
      << fmt("%.1f", map_s * 1e3)
      << " ms, not timed below; GFLOP/s count 2 * pairs * Cin * Cout = " << fmt("%.3f", flops * 1e-9)
      << " GFLOP; 16-row blocks with any pair at an offset hold "
      << fmt("%.2f", double(executed) / double(pairs)) << "x the pair rows\n";
  out << "  pass          shader wall ms  GFLOP/s | kernel ms  GFLOP/s";
  for (const PeerSparseResult& peer : peers) out << " | Eigen " << peer.threads << " thr ms  GFLOP/s";
  out << " | ratio wall (kernel) | max rel err\n";
  int rc = 0;
  for (size_t p = 0; p < passes.size(); ++p) {
    const double t_wall = median(timing[p].wall_s), t_kernel = median(timing[p].kernel_s);
    out << "  " << (passes[p].first + std::string(12 - passes[p].first.size(), ' '))
        << fmt("%14.2f", t_wall * 1e3) << fmt("%9.1f", flops / t_wall * 1e-9) << " |"
        << fmt("%10.2f", t_kernel * 1e3) << fmt("%9.1f", flops / t_kernel * 1e-9);
    double t_peer = 1e30, err = 0;
    for (const PeerSparseResult& peer : peers) {
      const std::vector<double>& s = p == 0   ? peer.forward_s
                                     : p == 1 ? peer.input_grad_s
                                              : peer.weight_grad_s;
      const std::vector<float>& r = p == 0 ? peer.y : p == 1 ? peer.dx : peer.dw;
      t_peer = std::min(t_peer, median(s));
      err = std::max(err, max_relative_error(shader_out[p], r));
      out << " |" << fmt("%14.2f", median(s) * 1e3) << fmt("%9.1f", flops / median(s) * 1e-9);
    }
    out << " |" << fmt("%9.3f", t_peer / t_wall) << " (" << fmt("%.3f", t_peer / t_kernel) << ")        | "
        << fmt("%.2e", err) << "\n";
    // Float rounding grows with the terms of each sum: 27 Cin (forward), 27 Cout (input grad), n (weights).
    const double terms = p == 0 ? 27.0 * double(o.cin) : p == 1 ? 27.0 * double(o.cout) : double(n);
    const double tolerance = 1e-7 * terms + 1e-6;
    out << "    by op (mean device ms per pass):";
    for (const auto& [name, ms] : timing[p].op_ms) out << " " << name << " " << fmt("%.2f", ms / o.repeats);
    out << "\n";
    if (!(err <= tolerance)) {
      out << "  MISMATCH in " << passes[p].first << ": above " << fmt("%.1e", tolerance) << "\n";
      rc = 1;
    }
  }
  out << "  ratio = faster Eigen time / shader time (> 1: the shader is faster)\n";
  return rc;
}

}  // namespace uniplane::bench
