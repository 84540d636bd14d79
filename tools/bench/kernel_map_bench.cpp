#include "tools/bench/kernel_map_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "engine/ops/kernel_map.h"
#include "engine/ops/sparse_voxels.h"
#include "engine/tensor.h"
#include "engine/vk/context.h"
#include "engine/vk/profiler.h"
#include "tools/bench/bench_util.h"

namespace uniplane::bench {

namespace {

struct Timing {
  double wall_ms = 0, gpu_ms = 0;
};

// Median wall time and median summed device time of `run` (which records and submits itself).
Timing time_it(vk::Context& ctx, int repeats, const std::function<void()>& run) {
  run();  // warm-up: pipelines, first touch
  std::vector<double> wall, gpu;
  for (int r = 0; r < repeats; ++r) {
    ctx.profiler()->clear();
    const auto t0 = std::chrono::steady_clock::now();
    run();
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    double ms = 0;
    for (const vk::ProfiledDispatch& e : ctx.profiler()->events()) ms += e.ms();
    gpu.push_back(ms);
  }
  return {median(wall), median(gpu)};
}

// The six walls of a box room, one voxel thick, in a shuffled order with every edge and corner voxel
// listed by each wall that contains it (duplicates for sort + unique to remove).
std::vector<int32_t> room_walls(const std::array<int, 3>& d, std::mt19937& rng) {
  std::vector<std::array<int32_t, 4>> v;
  for (int a = 0; a < 3; ++a)
    for (int side = 0; side < 2; ++side) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      for (int i = 0; i < d[size_t(b)]; ++i)
        for (int j = 0; j < d[size_t(c)]; ++j) {
          std::array<int32_t, 4> p{0, 0, 0, 0};
          p[size_t(a)] = side ? d[size_t(a)] - 1 : 0;
          p[size_t(b)] = i;
          p[size_t(c)] = j;
          v.push_back(p);
        }
    }
  std::shuffle(v.begin(), v.end(), rng);
  std::vector<int32_t> flat;
  for (const auto& p : v) flat.insert(flat.end(), p.begin(), p.end());
  return flat;
}

}  // namespace

int run_kernel_map_bench(vk::Context& ctx, const KernelMapBenchOptions& o, std::ostream& out) {
  for (int a = 0; a < 3; ++a)
    if (o.room[size_t(a)] < 2 || o.room[size_t(a)] > 4096)
      throw Error("bench kernel-map: room sides must be in [2, 4096]");
  if (o.repeats < 1) throw Error("bench kernel-map: repeats must be >= 1");
  if (!ctx.profiler()) throw Error("bench kernel-map: the context needs profiling on for kernel timestamps");
  std::mt19937 rng(1);
  const std::vector<int32_t> walls = room_walls(o.room, rng);
  const Tensor raw = Tensor::from(ctx, {int64_t(walls.size() / 4), 4}, walls, "room_walls");
  const ops::FragmentGrid grid{{0, 0, 0}, 0.04, o.room};

  ops::SortedVoxels sorted;
  const Timing t_sort = time_it(ctx, o.repeats, [&] { sorted = ops::sort_unique(ctx, raw, 1); });
  const ops::SparseVoxels& set = sorted.set;
  const int64_t n = set.size();
  out << "kernel-map on " << ctx.caps().name << ": box room " << o.room[0] << "x" << o.room[1] << "x"
      << o.room[2] << " voxels, " << raw.dim(0) << " wall voxels listed, " << n << " unique, median of "
      << o.repeats << "\n";
  auto line = [&](const char* what, const Timing& t) {
    out << "  " << what << ": GPU " << fmt("%8.3f", t.gpu_ms) << " ms  wall " << fmt("%8.3f", t.wall_ms)
        << " ms\n";
  };
  line("sort + unique          ", t_sort);

  ops::VoxelLookup hash, dense;
  line("hash build             ", time_it(ctx, o.repeats, [&] {
         vk::Recorder rec(ctx);
         hash = ops::hash_lookup(rec, set);
         rec.submit_and_wait();
       }));
  line("dense index grid       ", time_it(ctx, o.repeats, [&] {
         vk::Recorder rec(ctx);
         dense = ops::dense_lookup(rec, grid, set);
         rec.submit_and_wait();
       }));
  ops::KernelMap sub_hash, sub_dense;
  line("submanifold 3^3 (hash) ", time_it(ctx, o.repeats, [&] {
         vk::Recorder rec(ctx);
         sub_hash = ops::submanifold_map(rec, set, hash);
         rec.submit_and_wait();
       }));
  line("submanifold 3^3 (dense)", time_it(ctx, o.repeats, [&] {
         vk::Recorder rec(ctx);
         sub_dense = ops::submanifold_map(rec, set, dense);
         rec.submit_and_wait();
       }));
  ops::Downsampled down;
  line("down 2^3 (+ out set)   ", time_it(ctx, o.repeats, [&] { down = ops::downsample_map(ctx, set); }));
  const ops::KernelMap up = ops::transposed_map(down.map);
  out << "  up 2^3: the down map's tensors, no GPU work; down/up sets " << n << " -> " << down.out.size()
      << "\n";

  // Host check: both lookups give the same map, each voxel's wall neighbours are found, up mirrors down.
  const auto a = sub_hash.nbr.download<int32_t>(), b = sub_dense.nbr.download<int32_t>();
  int64_t pairs = 0;
  for (int32_t j : a) pairs += j >= 0;
  const bool same = a == b && up.nbr.buffer() == down.map.nbr_t.buffer();
  // On a flat wall away from edges a voxel has at least 9 neighbours (its 3x3 patch of the wall).
  int64_t starved = 0;
  for (int64_t i = 0; i < n; ++i) {
    int found = 0;
    for (int64_t k = 0; k < 27; ++k) found += a[size_t(k * n + i)] >= 0;
    starved += found < 4;
  }
  out << "  submanifold pairs " << pairs << " ("
      << fmt("%.2f", double(pairs) / double(std::max<int64_t>(n, 1))) << " per voxel), hash and dense maps "
      << (a == b ? "identical" : "DIFFER") << ", voxels with < 4 pairs " << starved << "\n";
  return same && starved == 0 ? 0 : 1;
}

}  // namespace uniplane::bench
