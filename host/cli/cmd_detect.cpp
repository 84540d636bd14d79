// `uniplane detect SCENE -o OUT`: the whole network over a posed video: keyframes, fragments, backbone,
// coarse to fine, plane decoder, planes from masks and the tracked global plane map
// (host/pipeline/scene_reconstruction.h), exported in the input's own world frame as OUT/planes.json,
// OUT/planes.glb, OUT/planes_mesh.ply (PlanarRecon's id colours), OUT/planes.png and OUT/run.json. Weights
// from --weights (their config from the file's metadata), else random with a loud warning.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "host/cli/commands.h"
#include "host/cli/network_options.h"
#include "host/pipeline/scene_reconstruction.h"

namespace uniplane::cli {

namespace {

struct DetectArgs {
  NetworkArgs net;
  std::string out;
};

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, s < 10 ? "%.1f s" : "%.0f s", s);
  return b;
}

void run_detect(const DetectArgs& a, const GlobalOptions& g) {
  const auto start = std::chrono::steady_clock::now();
  pipeline::ReconstructOptions o = reconstruct_options(a.net);
  o.progress = [](const pipeline::FragmentProgress& p) {
    std::cout << pipeline::fragment_progress_line(p) << std::endl;
  };
  const pipeline::ScenePlan sp = plan_and_report(a.net, o);

  vk::Context ctx(context_options(g));
  const std::unique_ptr<pipeline::PipelineModel> model = load_model(ctx, a.net);
  const pipeline::SceneReconstruction r = pipeline::reconstruct_scene(ctx, *model, sp, o);
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const pipeline::ReconstructionFiles files =
      pipeline::write_reconstruction(a.out, r, run_fields("detect", a.net, *model, total_s));
  std::cout << r.planes.planes.size() << " planes (" << r.left_out.size() << " too small to export); wrote "
            << files.planes_json << ", " << files.planes_glb << ", " << files.planes_mesh
            << (files.planes_png.empty() ? std::string() : ", " + files.planes_png) << ", run.json in "
            << seconds(total_s) << "\n";
}

}  // namespace

void add_detect_command(CLI::App& app, GlobalOptions& g) {
  auto* cmd =
      app.add_subcommand("detect",
                         "Planes from a posed RGB video: the network over every fragment, plane decoder, "
                         "tracking, export (planes.json, planes.glb, planes_mesh.ply, planes.png)");
  auto a = std::make_shared<DetectArgs>();
  add_network_options(*cmd, a->net);
  cmd->add_option("-o,--out", a->out, "Output directory")->required();
  cmd->callback([a, &g] {
    check_network_options(a->net);
    run_detect(*a, g);
  });
}

}  // namespace uniplane::cli
