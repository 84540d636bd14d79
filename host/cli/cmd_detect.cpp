// `uniplane detect SCENE -o OUT`: the whole network over a posed video: keyframes, fragments, backbone,
// coarse to fine, plane decoder, planes from masks and the tracked global plane map
// (host/pipeline/plane_detector.h), exported in the input's own world frame as OUT/planes.json,
// OUT/planes.glb, OUT/planes_mesh.ply (PlanarRecon's id colours), OUT/planes.png and OUT/run.json. Weights
// from --weights (their config from the file's metadata), else random with a loud warning.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "engine/nn/checkpoint.h"
#include "engine/vk/error.h"
#include "host/cli/commands.h"
#include "host/cli/scene_mesh_options.h"
#include "host/export/glb_writer.h"
#include "host/export/planes_json.h"
#include "host/export/ply_writer.h"
#include "host/fragments/fragment_config.h"
#include "host/fragments/fragment_occupancy.h"
#include "host/gt/plane_render.h"
#include "host/pipeline/plane_detector.h"
#include "host/util/atomic_file.h"

namespace uniplane::cli {

namespace {

struct DetectArgs {
  std::string dir, out, weights, config = "small", fragment_config, layout, intrinsics_file, tum_camera;
  bool keep_world = false, no_tracking = false;
  int max_fragments = 0;
  uint64_t seed = 0;
  host::PlanesFromMasksOptions planes;
};

// The network: the checkpoint's own config when weights are given, else the named preset or JSON file.
pipeline::PipelineConfig model_config(const DetectArgs& a) {
  if (a.weights.empty()) return pipeline::PipelineConfig::load(a.config);
  const nn::CheckpointInfo info = nn::read_checkpoint_info(a.weights);
  if (info.config.empty())
    throw Error(a.weights + ": no \"config\" in the checkpoint's metadata (not a pipeline checkpoint)");
  return pipeline::PipelineConfig::from_json(info.config, a.weights);
}

host::SceneReadOptions read_options(const DetectArgs& a) {
  host::SceneReadOptions r = layout_read_options(a.layout, a.keep_world);
  r.intrinsics_file = a.intrinsics_file;
  r.tum_camera = a.tum_camera;
  return r;
}

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, s < 10 ? "%.1f s" : "%.0f s", s);
  return b;
}

nlohmann::json matrix_json(const Eigen::Matrix4d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2), m(i, 3)});
  return rows;
}

void run_detect(const DetectArgs& a, const GlobalOptions& g) {
  const auto start = std::chrono::steady_clock::now();
  host::FragmentConfig fc =
      a.fragment_config.empty() ? host::FragmentConfig{} : host::load_fragment_config(a.fragment_config);
  fc.keep_partial_tail = true;  // inference: the end of the video is reconstructed too
  const pipeline::ScenePlan sp = pipeline::plan_scene(a.dir, read_options(a), fc);
  for (const std::string& w : sp.scene.warnings) std::cout << "warning: " << w << "\n";
  const size_t total = a.max_fragments > 0
                           ? std::min<size_t>(sp.plan.fragments.size(), size_t(a.max_fragments))
                           : sp.plan.fragments.size();
  std::cout << a.dir << ": " << sp.scene.size() << " frames, " << sp.plan.keyframes.size() << " keyframes, "
            << sp.plan.fragments.size() << " fragments"
            << (total < sp.plan.fragments.size() ? " (running " + std::to_string(total) + ")" : "") << "\n";
  if (total == 0)
    throw Error(a.dir + ": no fragment to run (" + std::to_string(sp.plan.keyframes.size()) +
                " keyframes; a fragment needs at least 2 views)");

  const pipeline::PipelineConfig config = model_config(a);
  vk::Context ctx(context_options(g));
  pipeline::PipelineModel model(config);
  model.materialize(ctx, a.seed);
  if (a.weights.empty()) {
    std::cout << "WARNING: no --weights: the network has RANDOM weights (seed " << a.seed
              << "), so the planes below are meaningless; this run only exercises the pipeline end to end\n";
  } else {
    const nn::CheckpointInfo info = model.load(a.weights);
    std::cout << "weights: " << a.weights << " (step " << info.step << ")\n";
  }

  pipeline::DetectorOptions o;
  o.planes = a.planes;
  o.map.grid_origin_m = Eigen::Vector3d(fc.grid_origin_m[0], fc.grid_origin_m[1], fc.grid_origin_m[2]);
  o.tracking = !a.no_tracking;
  o.seed = a.seed;
  pipeline::PlaneDetector detector(ctx, model, o);
  const int width = int(config.backbone.width), height = int(config.backbone.height);
  nlohmann::json fragments = nlohmann::json::array();
  double elapsed_ms = 0;
  for (size_t f = 0; f < total; ++f) {
    const host::Fragment& fragment = sp.plan.fragments[f];
    if (fragment.frames.size() < 2) {
      std::cout << "fragment " << f + 1 << "/" << total << ": skipped (" << fragment.frames.size()
                << " view; the keep rule needs 2)\n";
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const pipeline::FragmentDetection d = detector.add_fragment(
        int(f), pipeline::scene_fragment_inputs(ctx, sp.scene, fragment, width, height));
    elapsed_ms += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() * 1e3;
    const double eta = elapsed_ms / double(f + 1) * double(total - f - 1) / 1e3;
    std::cout << "fragment " << f + 1 << "/" << total << " ["
              << std::string(size_t(20 * (f + 1) / total), '#')
              << std::string(20 - size_t(20 * (f + 1) / total), '.') << "] " << seconds(d.ms / 1e3)
              << ", ETA " << seconds(eta) << ": " << fragment.frames.size() << " views, " << d.voxels
              << " voxels, " << d.keys << " keys, " << d.track_queries << " track queries, " << d.planes
              << " planes (" << d.tracked << " tracked, " << d.geometric << " merged, " << d.created
              << " new); map " << detector.map().planes().size() << " planes" << std::endl;
    const ops::FragmentGrid grid = host::fragment_grid(fragment);
    fragments.push_back(
        {{"fragment", f},
         {"volume_origin", grid.origin},  // aligned frame, metres
         {"volume_size",
          {grid.dims[0] * grid.voxel_size, grid.dims[1] * grid.voxel_size, grid.dims[2] * grid.voxel_size}},
         {"views", fragment.frames.size()},
         {"voxels", d.voxels},
         {"keys", d.keys},
         {"track_queries", d.track_queries},
         {"planes", d.planes},
         {"tracked", d.tracked},
         {"merged", d.geometric},
         {"created", d.created},
         {"ms", d.ms},
         {"backbone_ms", d.timings.backbone_ms},
         {"decoder_ms", d.timings.decoder_ms}});
  }

  // Outputs in the input's own world frame.
  std::vector<int> left_out;
  const host::PlaneSet set = detector.map().to_plane_set(pipeline::export_options(sp.scene), &left_out);
  std::filesystem::create_directories(a.out);
  const std::string json = a.out + "/planes.json", glb = a.out + "/planes.glb",
                    ply = a.out + "/planes_mesh.ply", png = a.out + "/planes.png";
  host::write_planes_json(json, set);
  host::write_glb(glb, set);
  host::write_planarrecon_ply(ply, set);
  const bool rendered = !set.planes.empty();
  if (rendered) host::render_planes_png(png, set, {});
  nlohmann::json run = {
      {"command", "detect"},
      {"scene", a.dir},
      {"weights", a.weights.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.weights)},
      {"random_weights", a.weights.empty()},
      {"seed", a.seed},
      {"config", config.to_json()},
      {"fragments", fragments},
      {"planes", set.planes.size()},
      {"planes_left_out", left_out.size()},
      {"frame", "input world (the pose files' frame)"},
      {"world_from_input", matrix_json(sp.scene.alignment.world_from_input)},
      {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}};
  host::write_file_atomically(a.out + "/run.json", run.dump(2) + "\n");
  std::cout << set.planes.size() << " planes (" << left_out.size() << " too small to export); wrote " << json
            << ", " << glb << ", " << ply << (rendered ? ", " + png : std::string()) << ", run.json in "
            << seconds(run["seconds"].get<double>()) << "\n";
}

}  // namespace

void add_detect_command(CLI::App& app, GlobalOptions& g) {
  auto* cmd =
      app.add_subcommand("detect",
                         "Planes from a posed RGB video: the network over every fragment, plane decoder, "
                         "tracking, export (planes.json, planes.glb, planes_mesh.ply, planes.png)");
  auto a = std::make_shared<DetectArgs>();
  cmd->add_option("dir", a->dir, "Scene folder (ScanNet, 7-Scenes, TUM or a `uniplane synth` scene)")
      ->required();
  cmd->add_option("-o,--out", a->out, "Output directory")->required();
  cmd->add_option("--weights", a->weights, "Trained weights (.safetensors); without: random weights, loudly");
  cmd->add_option("--config", a->config, "Network without --weights: preset (small, tiny) or JSON file")
      ->capture_default_str();
  cmd->add_option("--fragment-config", a->fragment_config, "Keyframe and volume parameters (JSON)");
  cmd->add_option("--layout", a->layout, "Force the layout: scannet, scannet-sens, 7scenes, tum");
  cmd->add_option("--intrinsics", a->intrinsics_file, "Intrinsics file (9, 16 or 4 numbers) for every frame");
  cmd->add_option("--tum-camera", a->tum_camera, "TUM camera without intrinsics: fr1, fr2, fr3, default");
  cmd->add_flag("--keep-world", a->keep_world,
                "Take the input world as z-up: no up estimation, no floor shift");
  cmd->add_option("--max-fragments", a->max_fragments, "Run only the first N fragments (0: all)");
  cmd->add_flag("--no-tracking", a->no_tracking, "Every fragment on its own (no track queries)");
  cmd->add_option("--seed", a->seed, "Random weights and key subsets")->capture_default_str();
  cmd->add_option("--min-voxels", a->planes.min_voxels, "Fewest voxels of a plane in a fragment")
      ->capture_default_str();
  cmd->callback([a, &g] {
    if (a->planes.min_voxels < 3) throw CLI::ValidationError("--min-voxels", "must be >= 3");
    if (a->max_fragments < 0) throw CLI::ValidationError("--max-fragments", "must be >= 0");
    run_detect(*a, g);
  });
}

}  // namespace uniplane::cli
