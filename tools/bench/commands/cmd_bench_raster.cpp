// `uniplane bench raster` (registered by cmd_bench.cpp): the differentiable plane rasterizer.
#include <iostream>
#include <memory>

#include "engine/util/error.h"
#include "tools/bench/commands/bench_subcommands.h"
#include "tools/bench/raster_bench.h"

namespace uniplane::bench {

void add_bench_raster(CLI::App& bench, RunOptions& g) {
  auto o = std::make_shared<bench::RasterBenchOptions>();
  auto* cmd =
      bench.add_subcommand("raster",
                           "Differentiable plane rasterizer (ops::plane_raster), forward and backward, "
                           "beside an OpenMP CPU loop of the forward");
  cmd->add_option("--views", o->views, "Views")->capture_default_str();
  cmd->add_option("--planes", o->planes, "Plane counts (each one is a run)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--sizes", o->sizes, "Image sizes WxH (each one is a run)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--bins", o->bins, "Boundary samples per plane")->capture_default_str();
  cmd->add_option("--tau", o->tau, "Boundary softness (metres)")->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "Timed repeats (median reported)")->capture_default_str();
  cmd->add_option("--peer-threads", o->peer_threads, "OpenMP threads of the CPU peer")->capture_default_str();
  cmd->add_flag("!--no-backward", o->backward, "Skip the backward");
  cmd->callback([o, &g] {
    run_checked_bench(
        g, [&](vk::Context& ctx) { return bench::run_raster_bench(ctx, *o, std::cout); },
        "bench raster: the shader forward disagrees with the CPU peer");
  });
}

}  // namespace uniplane::bench
