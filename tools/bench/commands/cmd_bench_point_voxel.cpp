// `uniplane bench point-voxel` (registered by cmd_bench.cpp): SPVCNN's point branch ops.
#include <iostream>
#include <memory>

#include "engine/util/error.h"
#include "tools/bench/commands/bench_subcommands.h"
#include "tools/bench/point_voxel_bench.h"

namespace uniplane::bench {

void add_bench_point_voxel(CLI::App& bench, RunOptions& g) {
  auto o = std::make_shared<bench::PointVoxelBenchOptions>();
  auto* cmd = bench.add_subcommand("point-voxel",
                                   "SPVCNN point branch on a fragment's wall voxels: trilinear devoxelize, "
                                   "mean voxelize and their backwards vs an OpenMP CPU peer");
  cmd->add_option("--fragment", o->fragment, "Fragment size in finest voxels (x y z)")->capture_default_str();
  cmd->add_option("--ratio", o->ratio, "Coarse stride / point stride")->capture_default_str();
  cmd->add_option("--channels", o->channels, "Feature channels")->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "Timed repeats (median reported)")->capture_default_str();
  cmd->add_option("--peer-threads", o->peer_threads, "OpenMP threads of the CPU peer")->capture_default_str();
  cmd->callback([o, &g] {
    run_checked_bench(
        g, [&](vk::Context& ctx) { return bench::run_point_voxel_bench(ctx, *o, std::cout); },
        "bench point-voxel: a shader result disagrees with the CPU peer");
  });
}

}  // namespace uniplane::bench
