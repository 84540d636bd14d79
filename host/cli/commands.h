// Registration of the CLI's subcommands (one file each) and the options every command shares.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

#include "engine/vk/context.h"

namespace uniplane::cli {

struct GlobalOptions {
  std::string device;            // --device: index or name substring
  bool validation = false;       // --validation
  std::string profile;           // --profile FILE.json
  std::string cache_dir;         // --cache-dir (pipeline cache); default ~/.cache/uniplane
  bool no_cache = false;         // --no-cache
  std::string kernels = "auto";  // --kernels auto|cpu|gpu
  std::string shader_dir;        // --shader-dir: edited GLSL in place of the embedded SPIR-V
};

void add_global_options(CLI::App& app, GlobalOptions& g);
vk::ContextOptions context_options(const GlobalOptions& g);
// Writes --profile output (Chrome trace) and prints the per-shader table, if profiling was requested.
void finish_profile(vk::Context& ctx, const GlobalOptions& g);
// Runs a benchmark on a context with profiling on (its device times come from per-dispatch timestamps),
// then finish_profile.
void run_profiled_bench(const GlobalOptions& g, const std::function<void(vk::Context&)>& bench);
// The same for a benchmark that checks its results: a non-zero return of `bench` (a result that disagrees
// with its peer) throws Error with `mismatch`, after the profile is written.
void run_checked_bench(const GlobalOptions& g, const std::function<int(vk::Context&)>& bench,
                       const std::string& mismatch);

void add_devices_command(CLI::App& app, GlobalOptions& g);
void add_bench_command(CLI::App& app, GlobalOptions& g);
void add_bench_train_mlp(CLI::App& bench, GlobalOptions& g);  // cmd_bench_train_mlp.cpp
void add_bench_conv2d(CLI::App& bench, GlobalOptions& g);     // cmd_bench_conv2d.cpp
void add_bench_backbone(CLI::App& bench, GlobalOptions& g);   // cmd_bench_backbone.cpp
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
