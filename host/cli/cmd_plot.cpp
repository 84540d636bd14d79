// `uniplane plot CSV -o PNG`: redraws a loss or validation curve that `uniplane train` (or `bench
// train-mlp`) wrote as CSV, e.g. after a change to the plot or for a run copied from elsewhere.
#include <iostream>
#include <memory>

#include "host/cli/commands.h"
#include "host/util/loss_curve.h"

namespace uniplane::cli {

void add_plot_command(CLI::App& app, GlobalOptions&) {
  auto* cmd = app.add_subcommand("plot", "Draw a training curve CSV (loss.csv, val.csv) as a PNG");
  struct Args {
    std::string csv, png, title = "training curve";
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("csv", a->csv, "Curve CSV: step,<values...>,lr,step_ms")->required();
  cmd->add_option("-o,--out", a->png, "PNG to write")->required();
  cmd->add_option("--title", a->title, "Title above the plot")->capture_default_str();
  cmd->callback([a] {
    host::write_loss_curve_png(a->png, host::read_loss_curve_csv(a->csv), a->title);
    std::cout << "wrote " << a->png << "\n";
  });
}

}  // namespace uniplane::cli
