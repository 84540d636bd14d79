// `uniplane bench backbone`: the MNASNet + FPN backbone forward and forward + backward, per layer type.
#include <iostream>
#include <memory>

#include "tools/bench/backbone_bench.h"
#include "tools/bench/commands/bench_subcommands.h"

namespace uniplane::bench {

void add_bench_backbone(CLI::App& bench, RunOptions& g) {
  auto o = std::make_shared<bench::BackboneBenchOptions>();
  auto* cmd =
      bench.add_subcommand("backbone", "MNASNet + FPN backbone: ms per image, GFLOP/s, per layer type");
  cmd->add_option("--config", o->config, "small, paper, or a JSON config file")->capture_default_str();
  cmd->add_option("--batch", o->batch, "Images per forward (a fragment is 9)")->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "Timed repeats (median reported)")->capture_default_str();
  cmd->add_flag("--no-split", o->no_split, "Skip the per-layer-type timing");
  cmd->add_flag("!--no-torch-peer", o->torch_peer, "Skip the PyTorch CPU peer");
  cmd->add_option("--torch-peer-script", o->torch_peer_script,
                  "The PyTorch peer script (default: the bundled one)");
  cmd->add_option("--peer-threads", o->peer_threads, "Threads of the PyTorch peer (0: as lavapipe's)")
      ->capture_default_str();
  cmd->callback([o, &g] {
    run_profiled_bench(g, [&](vk::Context& ctx) { bench::run_backbone_bench(ctx, *o, std::cout); });
  });
}

}  // namespace uniplane::bench
