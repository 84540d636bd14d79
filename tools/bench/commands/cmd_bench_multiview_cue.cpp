// `uniplane bench multiview-cue` (registered by cmd_bench.cpp): how much a fragment's views say about
// depth in the generated rooms (tools/bench/multiview_cue.h).
#include <iostream>
#include <memory>

#include "tools/bench/commands/bench_subcommands.h"
#include "tools/bench/multiview_cue.h"

namespace uniplane::bench {

void add_bench_multiview_cue(CLI::App& bench, RunOptions& g) {
  auto o = std::make_shared<MultiviewCueOptions>();
  auto* cmd = bench.add_subcommand("multiview-cue",
                                   "The data's depth cue: colour std across a rendered fragment's views of "
                                   "points moved off the true depth, "
                                   "by plane kind");
  cmd->add_option("--seed", o->first_seed, "First scene seed")->capture_default_str();
  cmd->add_option("--scenes", o->scenes, "Scenes (consecutive seeds)")->capture_default_str();
  cmd->add_option("--views", o->views, "Views per fragment")->capture_default_str();
  cmd->add_option("--frame-step", o->frame_step, "Camera-path frames (30 fps) between views")
      ->capture_default_str();
  cmd->add_option("--width", o->width, "Rendered width (the network's input)")->capture_default_str();
  cmd->add_option("--height", o->height, "Rendered height")->capture_default_str();
  cmd->add_option("--pixel-step", o->pixel_step, "Every N-th pixel of the middle view")
      ->capture_default_str();
  cmd->callback([o, &g] {
    vk::Context ctx(context_options(g));
    run_multiview_cue(ctx, *o, std::cout);
  });
}

}  // namespace uniplane::bench
