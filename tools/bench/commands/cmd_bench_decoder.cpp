// `uniplane bench decoder`: the plane decoder per fragment, forward and forward + backward, and its
// attention dispatches' GFLOP/s, per preset and voxel count.
#include <iostream>
#include <memory>

#include "tools/bench/commands/bench_subcommands.h"
#include "tools/bench/decoder_bench.h"

namespace uniplane::bench {

void add_bench_decoder(CLI::App& bench, RunOptions& g) {
  auto o = std::make_shared<bench::DecoderBenchOptions>();
  auto* cmd = bench.add_subcommand(
      "decoder", "Plane decoder: ms per fragment (forward; forward + backward), attention GFLOP/s");
  cmd->add_option("--preset", o->presets, "Decoder configs: small, paper, or JSON files (repeatable)")
      ->capture_default_str();
  cmd->add_option("--voxels", o->voxels, "Finest voxels Nv per fragment, all of them keys (repeatable)")
      ->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "Timed repeats after a warm-up (median reported)")
      ->capture_default_str();
  cmd->add_flag("--no-backward", o->no_backward, "Forward only");
  cmd->callback([o, &g] {
    run_profiled_bench(g, [&](vk::Context& ctx) { bench::run_decoder_bench(ctx, *o, std::cout); });
  });
}

}  // namespace uniplane::bench
