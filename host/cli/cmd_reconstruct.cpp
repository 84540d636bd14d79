// `uniplane reconstruct SCENE -o OUT`: the user's command for planes from a posed RGB video. OUT is a
// folder (planes.json, planes.glb, planes_mesh.ply, planes.png, run.json and the previews plan.png and
// keyframe_<id>.png) or one file OUT.glb / OUT.ply / OUT.json (just that format). The weights are --weights,
// else the bundled model (pipeline::default_weights_path()), else random with a loud warning. A progress
// line per fragment with its ETA; --online DIR rewrites the plane set there after every fragment. --refine
// refines the reconstructed planes against the video (host/refine/refine_stage.h) before they are written:
// planes.json and planes_mesh.ply hold the refined planes, planes.glb them textured, run.json "refine" the
// held-out PSNR before and after.
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "engine/util/error.h"
#include "host/cli/commands.h"
#include "host/cli/network_options.h"
#include "host/export/glb_writer.h"
#include "host/export/plane_file.h"
#include "host/gt/plane_outputs.h"
#include "host/pipeline/default_weights.h"
#include "host/pipeline/reconstruction_previews.h"
#include "host/pipeline/scene_reconstruction.h"
#include "host/refine/refine_stage.h"
#include "host/util/atomic_file.h"

namespace uniplane::cli {

namespace {

struct ReconstructArgs {
  NetworkArgs net;
  std::string out, online, previews;
  bool no_previews = false;
  int preview_keyframes = 3;
  bool refine = false;
  host::RefineOptions refine_options;
};

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, s < 10 ? "%.1f s" : "%.0f s", s);
  return b;
}

void run_reconstruct(ReconstructArgs a, const GlobalOptions& g) {
  const auto start = std::chrono::steady_clock::now();
  const bool one_file = host::is_plane_file_path(a.out);
  pipeline::ReconstructOptions o = reconstruct_options(a.net);
  o.progress = [](const pipeline::FragmentProgress& p) {
    std::cout << pipeline::fragment_progress_line(p) << std::endl;
  };
  if (!a.online.empty()) {
    o.on_fragment = [&a, fragments = 0](const host::PlaneSet& set) mutable {
      host::write_plane_outputs(a.online, set, host::PlyMesh{});
      host::write_file_atomically(a.online + "/online.json",
                                  nlohmann::json({{"fragments_done", ++fragments},
                                                  {"planes", set.planes.size()},
                                                  {"frame", "input world (the pose files' frame)"}})
                                          .dump(2) +
                                      "\n");
    };
  }
  const pipeline::ScenePlan sp = plan_and_report(a.net, o);

  vk::Context ctx(context_options(g));
  const std::unique_ptr<pipeline::PipelineModel> model = load_model(ctx, a.net);
  pipeline::SceneReconstruction r = pipeline::reconstruct_scene(ctx, *model, sp, o);
  std::optional<host::PlaneSet> textured;
  nlohmann::json refine_report;
  if (a.refine) {
    // A reconstruction without a plane to refine is still a result: say so and write it unrefined.
    try {
      host::RefinedPlanes refined = host::refine_in_input_world(ctx, sp.scene, r.planes, r.world_from_input,
                                                                a.refine_options, std::cout);
      r.planes = std::move(refined.plain);
      textured = std::move(refined.textured);
      refine_report = std::move(refined.report);
      std::cout << "refine: held-out PSNR " << refine_report.at("psnr_heldout_before").get<double>() << " -> "
                << refine_report.at("psnr_heldout_after").get<double>() << " dB\n";
    } catch (const Error& e) {
      std::cout << "refine: skipped: " << e.what() << "\n";
      refine_report = {{"skipped", e.what()}};
    }
  }
  std::string wrote;
  if (one_file) {
    std::string ext = std::filesystem::path(a.out).extension().string();
    for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    host::write_plane_file(a.out, textured && ext == ".glb" ? *textured : r.planes);
    wrote = a.out;
  } else {
    const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    nlohmann::json fields = run_fields("reconstruct", a.net, *model, total_s);
    if (a.refine) fields["refine"] = refine_report;
    const pipeline::ReconstructionFiles files = pipeline::write_reconstruction(a.out, r, fields);
    if (textured) host::write_glb(files.planes_glb, *textured);
    wrote = files.planes_json + ", " + files.planes_glb + ", " + files.planes_mesh +
            (files.planes_png.empty() ? std::string() : ", " + files.planes_png) + ", " + files.run_json;
  }
  const std::string preview_dir = !a.previews.empty() ? a.previews : one_file || a.no_previews ? "" : a.out;
  if (!preview_dir.empty()) {
    pipeline::PreviewOptions po;
    po.keyframes = a.preview_keyframes;
    const pipeline::PreviewFiles p = pipeline::write_reconstruction_previews(preview_dir, sp, r, po);
    if (!p.plan.empty()) wrote += ", " + p.plan;
    for (const std::string& f : p.overlays) wrote += ", " + f;
  }
  std::cout << r.planes.planes.size() << " planes (" << r.left_out.size() << " too small to export); wrote "
            << wrote << " in "
            << seconds(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count())
            << "\n";
}

}  // namespace

void add_reconstruct_command(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand(
      "reconstruct",
      "Planes from a posed RGB video with the bundled (or given) model, in the input's world frame: a "
      "folder of files and previews, or one .glb / .ply / .json file");
  auto a = std::make_shared<ReconstructArgs>();
  add_network_options(*cmd, a->net);
  cmd->add_option("-o,--out", a->out, "Output folder, or one file OUT.glb, OUT.ply or OUT.json")->required();
  cmd->add_option(
      "--online", a->online,
      "Folder rewritten after every fragment: planes.json, planes.glb, planes_mesh.ply, online.json");
  cmd->add_option("--previews", a->previews,
                  "Folder for plan.png and the keyframe overlays (default: OUT when it is a folder)");
  cmd->add_flag("--no-previews", a->no_previews, "No preview pictures");
  cmd->add_option("--preview-keyframes", a->preview_keyframes, "Keyframes to overlay the planes on")
      ->capture_default_str();
  cmd->add_flag("--refine", a->refine,
                "Refine the planes by differentiable rasterization against the video before writing them "
                "(textured planes.glb; PSNR in run.json)");
  cmd->add_flag("--refine-mlp", a->refine_options.mlp, "Refine through the boundary and colour MLPs");
  cmd->add_option("--refine-steps", a->refine_options.max_steps, "Most refinement steps")
      ->capture_default_str();
  cmd->add_option("--refine-width", a->refine_options.width, "Refinement's working image width")
      ->capture_default_str();
  cmd->add_option("--refine-frames", a->refine_options.frames, "Frames refinement uses")
      ->capture_default_str();
  cmd->add_option("--refine-align-iterations", a->refine_options.multiview_align.iterations,
                  "Multi-view Gauss-Newton iterations aligning the geometry before the photometric fit")
      ->capture_default_str();
  cmd->add_option("--refine-depth-softness", a->refine_options.depth_softness,
                  "Soft depth order of the rasterizer (m); 0: hard order")
      ->capture_default_str();
  cmd->callback([a, &g] {
    check_network_options(a->net);
    if (a->preview_keyframes < 0) throw CLI::ValidationError("--preview-keyframes", "must be >= 0");
    // Refinement runs after the whole reconstruction: its options are refused before it, not after.
    if (a->refine) host::validate_refine_options(a->refine_options, "reconstruct --refine");
    run_reconstruct(*a, g);
  });
}

}  // namespace uniplane::cli
