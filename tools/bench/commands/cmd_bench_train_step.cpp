// `uniplane bench train-step`: whole training steps of one fragment, timed by stage
// (tools/bench/train_step_bench.h).
#include <iostream>
#include <memory>

#include "tools/bench/commands/bench_subcommands.h"
#include "tools/bench/train_step_bench.h"

namespace uniplane::bench {

void add_bench_train_step(CLI::App& bench, RunOptions& g) {
  auto a = std::make_shared<TrainStepBenchOptions>();
  auto* cmd = bench.add_subcommand(
      "train-step",
      "Whole training steps of one synthetic fragment (forward, targets, losses, backward, AdamW): wall time "
      "per stage, then device time, dispatches and GFLOP/s per stage and per op from one profiled step");
  cmd->add_option("--config", a->config, "Training preset (cpu, small, tiny) or train config JSON")
      ->capture_default_str();
  cmd->add_option("--steps", a->steps, "Timed steps (median)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--warmup", a->warmup, "Untimed steps first")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", a->seed, "Seed of the weights and the sample")->capture_default_str();
  cmd->add_option("--scene-seed", a->scene_seed, "Generator seed of the scene")->capture_default_str();
  cmd->add_option("--top-ops", a->top_ops, "Rows of the per-op table (0: none)")->capture_default_str();
  cmd->add_flag("!--no-profile", a->profile, "Skip the profiled step");
  cmd->callback([a, &g] { run_train_step_bench(context_options(g), *a, std::cout); });
}

}  // namespace uniplane::bench
