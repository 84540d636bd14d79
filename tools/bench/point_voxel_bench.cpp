#include "tools/bench/point_voxel_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "engine/ops/point_voxel.h"
#include "engine/ops/sparse_voxels.h"
#include "engine/tensor.h"
#include "engine/util/error.h"
#include "engine/vk/context.h"
#include "engine/vk/profiler.h"
#include "tools/bench/bench_util.h"
#include "tools/bench/point_voxel_peer.h"

namespace uniplane::bench {

namespace {

// The six walls of the fragment box, one voxel thick, sorted and unique.
std::vector<int32_t> box_walls(const std::array<int, 3>& d) {
  std::vector<int32_t> flat;
  for (int z = 0; z < d[2]; ++z)
    for (int y = 0; y < d[1]; ++y)
      for (int x = 0; x < d[0]; ++x)
        if (x == 0 || y == 0 || z == 0 || x == d[0] - 1 || y == d[1] - 1 || z == d[2] - 1)
          flat.insert(flat.end(), {x, y, z, 0});
  return flat;  // x fastest, then y, then z: already the (b, z, y, x) key order
}

}  // namespace

int run_point_voxel_bench(vk::Context& ctx, const PointVoxelBenchOptions& o, std::ostream& out) {
  for (int a = 0; a < 3; ++a)
    if (o.fragment[size_t(a)] < 2 || o.fragment[size_t(a)] > 1024)
      throw Error("bench point-voxel: fragment sides must be in [2, 1024]");
  if (o.ratio < 1 || o.ratio > 16) throw Error("bench point-voxel: ratio must be in [1, 16]");
  if (o.channels < 1 || o.channels > 1024) throw Error("bench point-voxel: channels must be in [1, 1024]");
  if (o.repeats < 1) throw Error("bench point-voxel: repeats must be >= 1");
  if (o.peer_threads < 1) throw Error("bench point-voxel: peer threads must be >= 1");
  if (!ctx.profiler()) throw Error("bench point-voxel: the context needs profiling on for kernel timestamps");
  const std::vector<int32_t> walls = box_walls(o.fragment);
  const int64_t np = int64_t(walls.size() / 4);
  const ops::SparseVoxels points{1, Tensor::from(ctx, {np, 4}, walls, "walls"), {}};
  const ops::SparseVoxels coarse = ops::sort_unique(ctx, points.coords, o.ratio, o.ratio).set;
  const int64_t nv = coarse.size(), ch = o.channels;
  const ops::FragmentGrid grid{{0, 0, 0}, 0.04, o.fragment};

  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  const auto random = [&](int64_t n) {
    std::vector<float> v(static_cast<size_t>(n));
    for (float& x : v) x = u(rng);
    return v;
  };
  const std::vector<float> voxel = random(nv * ch), pts = random(np * ch), grad_v = random(nv * ch);
  const Tensor t_voxel = Tensor::from(ctx, {nv, ch}, voxel, "voxel"),
               t_pts = Tensor::from(ctx, {np, ch}, pts, "points"),
               t_grad_v = Tensor::from(ctx, {nv, ch}, grad_v, "grad_voxels");

  ops::PointVoxelMap map;
  const ProfiledTiming t_map = time_profiled(ctx, o.repeats, [&] {
    vk::Recorder rec(ctx);
    map = ops::point_voxel_map(rec, grid, points, coarse);
    rec.submit_and_wait();
  });
  Tensor results[4];
  const std::function<Tensor(vk::Recorder&)> passes[4] = {
      [&](vk::Recorder& r) { return ops::devoxelize(r, map, t_voxel); },
      [&](vk::Recorder& r) { return ops::devoxelize_backward(r, map, t_pts); },
      [&](vk::Recorder& r) { return ops::voxelize_mean(r, map, t_pts); },
      [&](vk::Recorder& r) { return ops::voxelize_mean_backward(r, map, t_grad_v); }};
  const char* names[4] = {"devoxelize         ", "devoxelize backward", "voxelize mean      ",
                          "voxelize mean back "};
  ProfiledTiming timings[4];
  for (int p = 0; p < 4; ++p)
    timings[p] = time_profiled(ctx, o.repeats, [&] {
      vk::Recorder rec(ctx);
      results[p] = passes[p](rec);
      rec.submit_and_wait();
    });

  const std::vector<int32_t> corner_rows = map.corner_rows.download<int32_t>(),
                             cell_rows = map.cell_rows.download<int32_t>();
  const std::vector<float> corner_weights = map.corner_weights.download<float>();
  const PeerPointVoxelProblem problem{np,         nv,     ch,   &corner_rows, &corner_weights,
                                      &cell_rows, &voxel, &pts, &grad_v};
  std::vector<PeerPointVoxelResult> peers{cpu_point_voxel(problem, o.repeats, o.peer_threads)};
  if (o.peer_threads > 1) peers.push_back(cpu_point_voxel(problem, o.repeats, 1));

  out << "point-voxel on " << ctx.caps().name << ": " << np << " wall points (stride 1) of a "
      << o.fragment[0] << "x" << o.fragment[1] << "x" << o.fragment[2] << " fragment, " << nv
      << " coarse voxels (stride " << o.ratio << "), C " << ch << ", median of " << o.repeats << "\n";
  out << "  map (index grids, corners, counts): GPU " << fmt("%.3f", t_map.gpu_ms) << " ms  wall "
      << fmt("%.3f", t_map.wall_ms) << " ms; last repeat:";
  for (const auto& [name, ms] : t_map.last) out << " " << name << " " << fmt("%.2f", ms);
  out << " ms\n";
  out << "  pass                 MFLOP | kernel ms  GFLOP/s  GB/s | wall ms";
  for (const PeerPointVoxelResult& peer : peers) out << " | CPU " << peer.threads << " thr ms";
  out << " | ratio kernel (wall) | max rel err\n";
  bool ok = true;
  for (int p = 0; p < 4; ++p) {
    const ProfiledTiming& t = timings[p];
    const std::vector<float> got = results[p].download<float>();
    double best = 1e30, err = 0;
    out << "  " << names[p] << fmt("%9.2f", t.flops * 1e-6) << " |" << fmt("%10.3f", t.gpu_ms)
        << fmt("%9.2f", t.flops / (t.gpu_ms * 1e6)) << fmt("%6.1f", t.bytes / (t.gpu_ms * 1e6)) << " |"
        << fmt("%8.3f", t.wall_ms);
    for (const PeerPointVoxelResult& peer : peers) {
      const double ms = median(peer.seconds[p]) * 1e3;
      best = std::min(best, ms);
      err = std::max(err, max_rel_err(got, peer.out[p]));
      out << " |" << fmt("%11.3f", ms);
    }
    out << " |" << fmt("%8.3f", best / t.gpu_ms) << " (" << fmt("%.3f", best / t.wall_ms) << ")   | "
        << fmt("%.2e", err) << "\n";
    ok = ok && err <= 1e-5;
  }
  out << "  ratio = faster CPU peer time / shader time (> 1: the shader is faster); FLOPs as the ops declare "
         "them (devoxelize backward: the 8 corner FMAs per point and channel, not the index-grid probes)\n";
  return ok ? 0 : 1;
}

}  // namespace uniplane::bench
