// `uniplane train --config C --data D --out RUN`: trains the whole network (host/training/trainer.h) and
// writes RUN/model.safetensors, the curves, checkpoints and validation scores; `--resume RUN` continues a
// run from its newest checkpoint with the run's own config and data.
#include <iostream>
#include <memory>

#include "engine/util/error.h"
#include "host/cli/commands.h"
#include "host/training/trainer.h"

namespace uniplane::cli {

namespace {

struct TrainArgs {
  std::string config = "cpu", data = "synth", out, resume, init;
  bool init_matching = false;
  double max_minutes = 0;
  int64_t stop_after = 0, steps = 0;
  bool seed_set = false;
  uint64_t seed = 0;
};

}  // namespace

void add_train_command(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand(
      "train",
      "Train the network on synthetic scenes: progress, loss and validation curves (CSV, PNG), checkpoints, "
      "--resume, and RUN/model.safetensors for detect");
  auto a = std::make_shared<TrainArgs>();
  cmd->add_option("--config", a->config, "Training config: preset (cpu, tiny, small) or JSON file")
      ->capture_default_str();
  cmd->add_option("--data", a->data, "Data spec: synth (the defaults) or JSON file")->capture_default_str();
  cmd->add_option("--out", a->out, "Run folder (new)");
  cmd->add_option("--resume", a->resume, "Continue this run folder from its newest checkpoint");
  auto* init = cmd->add_option("--init", a->init, "Start from these weights (a later training stage)");
  cmd->add_flag("--init-matching", a->init_matching,
                "With --init: load only the tensors whose name and shape match this model (a stage that "
                "changes layers); the rest keep their fresh initialisation and are listed")
      ->needs(init);
  cmd->add_option("--steps", a->steps, "Override the config's total steps");
  auto* seed = cmd->add_option("--seed", a->seed, "Override the config's seed (weights, samples, draws)");
  cmd->add_option("--max-minutes", a->max_minutes, "Checkpoint and stop after this long (resume later)");
  cmd->add_option("--stop-after", a->stop_after, "Checkpoint and stop after this many steps in total");
  cmd->callback([a, seed, &g] {
    if (a->out.empty() == a->resume.empty())
      throw CLI::ValidationError("--out / --resume", "give exactly one: --out RUN (new) or --resume RUN");
    host::training::TrainRunOptions o;
    host::training::TrainConfig config;
    host::training::DataSpec data;
    if (!a->resume.empty()) {
      host::training::RunConfig rc = host::training::read_run_config(a->resume);
      config = rc.train;
      data = rc.data;
      o.command = rc.command;
      o.init = rc.init;
      o.out = a->resume;
      o.resume = true;
      if (a->steps > 0 || *seed || !a->init.empty())
        throw CLI::ValidationError("--resume", "a resumed run keeps its own --steps, --seed and --init");
    } else {
      config = host::training::TrainConfig::load(a->config);
      data = host::training::DataSpec::load(a->data);
      if (a->steps > 0) config.steps = a->steps;
      if (*seed) config.seed = a->seed;
      config.validate("--config " + a->config);
      o.out = a->out;
      o.init = a->init;
      o.init_matching = a->init_matching;
      o.command = "uniplane train --config " + a->config + " --data " + a->data + " --out " + a->out +
                  (a->steps > 0 ? " --steps " + std::to_string(a->steps) : "") +
                  (*seed ? " --seed " + std::to_string(a->seed) : "") +
                  (a->init.empty() ? "" : " --init " + a->init) +
                  (a->init_matching ? " --init-matching" : "");
    }
    o.device = context_options(g);
    o.max_minutes = a->max_minutes;
    o.stop_after_step = a->stop_after;
    const host::training::TrainSummary s = host::training::train(config, data, o);
    std::cout << "trained steps " << s.first_step << ".." << s.last_step << " in " << s.seconds
              << " s (data wait " << s.data_wait_ms / 1e3 << " s)"
              << (s.finished ? "" : "; not finished: continue with --resume " + o.out) << "\n";
  });
}

}  // namespace uniplane::cli
