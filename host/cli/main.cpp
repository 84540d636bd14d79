// The `uniplane` command line: one subcommand per file in host/cli/ (the bench commands in
// tools/bench/commands/).
#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

#include "host/cli/commands.h"
#include "tools/bench/bench_commands.h"

int main(int argc, char** argv) {
  CLI::App app{"UniPlane-VK: 3D plane reconstruction from posed monocular video, on Vulkan compute"};
  app.set_version_flag("--version", std::string("uniplane ") + UNIPLANE_VERSION);
  app.require_subcommand(1);
  uniplane::cli::GlobalOptions global;
  uniplane::cli::add_global_options(app, global);
  uniplane::cli::add_devices_command(app, global);
  uniplane::bench::add_bench_command(app, global);
  uniplane::cli::add_eval_command(app, global);
  uniplane::cli::add_info_command(app, global);
  uniplane::cli::add_synth_command(app, global);
  uniplane::cli::add_gt_command(app, global);
  uniplane::cli::add_baseline_command(app, global);
  uniplane::cli::add_render_command(app, global);
  uniplane::cli::add_detect_command(app, global);
  uniplane::cli::add_train_command(app, global);
  uniplane::cli::add_plot_command(app, global);
  uniplane::cli::add_reconstruct_command(app, global);
  uniplane::cli::add_batch_command(app, global);
  uniplane::cli::add_profile_command(app, global);
  uniplane::cli::add_refine_command(app, global);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "uniplane: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
