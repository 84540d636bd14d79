// `uniplane bench backproject` (registered by cmd_bench.cpp): back-projection per level of a fragment.
#include <iostream>
#include <memory>

#include "tools/bench/backproject_bench.h"
#include "tools/bench/commands/bench_subcommands.h"

namespace uniplane::bench {

void add_bench_backproject(CLI::App& bench, RunOptions& g) {
  auto o = std::make_shared<bench::BackprojectBenchOptions>();
  auto* cmd = bench.add_subcommand(
      "backproject", "Back-projection forward and backward per level of a 96^3 fragment, 9 views");
  cmd->add_option("--width", o->image_width, "Input image width (maps are 1/16, 1/8, 1/4 of it)")
      ->capture_default_str();
  cmd->add_option("--height", o->image_height, "Input image height")->capture_default_str();
  cmd->add_option("--views", o->views, "Views per fragment")->capture_default_str();
  cmd->add_option("--voxels1", o->voxels_level1, "Voxels of level 1 (8 cm)")->capture_default_str();
  cmd->add_option("--voxels2", o->voxels_level2, "Voxels of level 2 (4 cm)")->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "Timed repeats (median reported)")->capture_default_str();
  cmd->callback([o, &g] {
    run_profiled_bench(g, [&](vk::Context& ctx) { bench::run_backproject_bench(ctx, *o, std::cout); });
  });
}

}  // namespace uniplane::bench
