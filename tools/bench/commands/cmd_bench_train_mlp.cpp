// `uniplane bench train-mlp`: the MLP training task (tools/bench/mlp_task.h) timed, with its loss curve
// written as CSV and PNG.
#include <iostream>
#include <memory>

#include "host/util/loss_curve.h"
#include "tools/bench/commands/bench_subcommands.h"
#include "tools/bench/train_mlp_bench.h"

namespace uniplane::bench {

namespace {
struct TrainMlpArgs {
  bench::MlpTaskOptions task;
  int64_t warmup_steps = 5;
  std::string out = "train_mlp";
  std::string checkpoint;
};
}  // namespace

void add_bench_train_mlp(CLI::App& bench, RunOptions& g) {
  auto a = std::make_shared<TrainMlpArgs>();
  auto* cmd = bench.add_subcommand(
      "train-mlp",
      "Train an MLP (GEMM + bias + ReLU, tape, AdamW) to fit sin(pi x) cos(pi y): steps/s, GFLOP/s");
  cmd->add_option("--samples", a->task.samples, "Training points (full batch)")->capture_default_str();
  cmd->add_option("--hidden", a->task.hidden, "Hidden width")->capture_default_str();
  cmd->add_option("--layers", a->task.hidden_layers, "Hidden layers")->capture_default_str();
  cmd->add_option("--steps", a->task.steps, "Training steps")->capture_default_str();
  cmd->add_option("--lr", a->task.lr, "Peak learning rate (warm-up, then cosine)")->capture_default_str();
  cmd->add_option("--warmup", a->task.warmup, "Warm-up steps of the schedule")->capture_default_str();
  cmd->add_option("--seed", a->task.seed, "Seed of the parameters and the data")->capture_default_str();
  cmd->add_option("--untimed", a->warmup_steps, "First steps left out of the rates (pipeline creation)")
      ->capture_default_str();
  cmd->add_option("-o,--out", a->out, "Output prefix: writes PREFIX.csv and PREFIX.png")
      ->capture_default_str();
  cmd->add_flag("--per-parameter-update", a->task.per_parameter_update,
                "One AdamW dispatch per parameter (to measure the flat arena's gain)");
  cmd->add_option("--checkpoint", a->checkpoint,
                  "Also save the final parameters + AdamW state (safetensors)");
  cmd->callback([a, &g] {
    vk::Context ctx(context_options(g));
    const bench::TrainMlpBenchResult r =
        bench::run_train_mlp_bench(ctx, a->task, a->warmup_steps, a->checkpoint, std::cout);
    host::LossCurve curve;
    curve.loss_names = {"mse"};
    for (const bench::StepRecord& s : r.records) curve.add(s.step, {s.loss}, s.lr, s.step_ms);
    host::write_loss_curve_csv(a->out + ".csv", curve);
    host::write_loss_curve_png(a->out + ".png", curve, "train-mlp: MSE fitting sin(pi x) cos(pi y)");
    std::cout << "wrote " << a->out << ".csv and " << a->out << ".png\n";
    finish_profile(ctx, g);
  });
}

}  // namespace uniplane::bench
