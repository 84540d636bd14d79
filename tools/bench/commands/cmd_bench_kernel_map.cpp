// `uniplane bench kernel-map` (registered by cmd_bench.cpp): sparse voxel set and kernel-map building.
#include <iostream>
#include <memory>

#include "engine/util/error.h"
#include "tools/bench/commands/bench_subcommands.h"
#include "tools/bench/kernel_map_bench.h"

namespace uniplane::bench {

void add_bench_kernel_map(CLI::App& bench, RunOptions& g) {
  auto o = std::make_shared<bench::KernelMapBenchOptions>();
  auto* cmd = bench.add_subcommand(
      "kernel-map",
      "Sparse voxel set (sort + unique, hash, index grid) and kernel maps on a box room's walls");
  cmd->add_option("--room", o->room, "Room size in voxels (x y z)")->expected(3)->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "Timed repeats (median reported)")->capture_default_str();
  cmd->callback([o, &g] {
    run_checked_bench(
        g, [&](vk::Context& ctx) { return bench::run_kernel_map_bench(ctx, *o, std::cout); },
        "bench kernel-map: the maps failed the host check");
  });
}

}  // namespace uniplane::bench
