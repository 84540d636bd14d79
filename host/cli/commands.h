// Registration of the CLI's subcommands (one file each; the bench commands register from tools/bench,
// tools/bench/bench_commands.h) and the options every command shares.
#pragma once

#include <CLI/CLI.hpp>

#include "host/util/run_options.h"

namespace uniplane::cli {

// The options every command shares (host/util/run_options.h, also read by the bench commands of
// tools/bench); context_options(g) and finish_profile(ctx, g) come with them.
using GlobalOptions = host::RunOptions;
using host::context_options;
using host::finish_profile;

void add_global_options(CLI::App& app, GlobalOptions& g);

void add_devices_command(CLI::App& app, GlobalOptions& g);
void add_eval_command(CLI::App& app, GlobalOptions& g);
void add_info_command(CLI::App& app, GlobalOptions& g);
void add_synth_command(CLI::App& app, GlobalOptions& g);
void add_gt_command(CLI::App& app, GlobalOptions& g);
void add_baseline_command(CLI::App& app, GlobalOptions& g);
void add_baseline_neuralrecon(CLI::App& baseline, GlobalOptions& g);  // cmd_baseline_neuralrecon.cpp
void add_render_command(CLI::App& app, GlobalOptions& g);
void add_detect_command(CLI::App& app, GlobalOptions& g);
void add_train_command(CLI::App& app, GlobalOptions& g);
void add_plot_command(CLI::App& app, GlobalOptions& g);
void add_reconstruct_command(CLI::App& app, GlobalOptions& g);
void add_batch_command(CLI::App& app, GlobalOptions& g);
void add_profile_command(CLI::App& app, GlobalOptions& g);
void add_refine_command(CLI::App& app, GlobalOptions& g);  // cmd_refine.cpp

}  // namespace uniplane::cli
