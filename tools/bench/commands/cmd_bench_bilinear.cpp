// `uniplane bench bilinear` (registered by cmd_bench.cpp): bilinear sampling of feature maps at points.
#include <iostream>
#include <memory>

#include "engine/util/error.h"
#include "tools/bench/bilinear_bench.h"
#include "tools/bench/commands/bench_subcommands.h"

namespace uniplane::bench {

void add_bench_bilinear(CLI::App& bench, RunOptions& g) {
  auto o = std::make_shared<bench::BilinearBenchOptions>();
  auto* cmd =
      bench.add_subcommand("bilinear",
                           "Bilinear sampling of feature maps at points (ops::bilinear_sample), forward "
                           "and backward vs an OpenMP CPU peer");
  cmd->add_option("--maps", o->maps, "Feature maps (views)")->capture_default_str();
  cmd->add_option("--height", o->height, "Map height")->capture_default_str();
  cmd->add_option("--width", o->width, "Map width")->capture_default_str();
  cmd->add_option("--channels", o->channels, "Channels")->capture_default_str();
  cmd->add_option("--points", o->points, "Points in all, split evenly over the maps")->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "Timed repeats (median reported)")->capture_default_str();
  cmd->add_option("--peer-threads", o->peer_threads, "OpenMP threads of the CPU peer")->capture_default_str();
  cmd->callback([o, &g] {
    run_checked_bench(
        g, [&](vk::Context& ctx) { return bench::run_bilinear_bench(ctx, *o, std::cout); },
        "bench bilinear: a shader result disagrees with the CPU peer");
  });
}

}  // namespace uniplane::bench
