// `uniplane bench conv2d`: the conv2d schemes on the backbone's layer types, beside the GEMM.
#include <iostream>
#include <memory>

#include "tools/bench/commands/bench_subcommands.h"
#include "tools/bench/conv2d_bench.h"

namespace uniplane::bench {

void add_bench_conv2d(CLI::App& bench, RunOptions& g) {
  auto o = std::make_shared<bench::Conv2dBenchOptions>();
  auto* cmd = bench.add_subcommand(
      "conv2d", "conv2d forward/backward (3x3 dense, 1x1, depthwise), every scheme, beside the GEMM");
  cmd->add_option("--repeats", o->repeats, "Timed repeats (median reported)")->capture_default_str();
  cmd->add_flag("--auto-only", o->auto_only, "Time only the automatically chosen scheme");
  cmd->callback([o, &g] {
    run_profiled_bench(g, [&](vk::Context& ctx) { bench::run_conv2d_bench(ctx, *o, std::cout); });
  });
}

}  // namespace uniplane::bench
