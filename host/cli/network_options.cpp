#include "host/cli/network_options.h"

#include <iostream>

#include "engine/nn/checkpoint.h"
#include "engine/util/error.h"
#include "host/cli/scene_mesh_options.h"
#include "host/fragments/fragment_config.h"
#include "host/pipeline/default_weights.h"

namespace uniplane::cli {

void add_network_options(CLI::App& cmd, NetworkArgs& a, bool detector, bool scene_argument) {
  if (scene_argument)
    cmd.add_option("dir", a.dir, "Scene folder (ScanNet, 7-Scenes, TUM or a `uniplane synth` scene)")
        ->required();
  cmd.add_option("--weights", a.weights, "Trained weights (.safetensors); default: the bundled model");
  cmd.add_option("--config", a.config,
                 "Random weights of this network (ignored with --weights, which carry their config): preset "
                 "(paper, small, cpu, tiny) or JSON file (smoke runs)");
  cmd.add_flag("--random-weights", a.random_weights,
               "Ignore the bundled model: random weights of --config (default small)");
  cmd.add_option("--fragment-config", a.fragment_config, "Keyframe and volume parameters (JSON)");
  cmd.add_option("--layout", a.layout, "Force the layout: scannet, scannet-sens, 7scenes, tum");
  cmd.add_option("--intrinsics", a.intrinsics_file, "Intrinsics file (9, 16 or 4 numbers) for every frame");
  cmd.add_option("--tum-camera", a.tum_camera, "TUM camera without intrinsics: fr1, fr2, fr3, default");
  cmd.add_flag("--keep-world", a.keep_world,
               "Take the input world as z-up: no up estimation, no floor shift");
  cmd.add_option("--max-fragments", a.max_fragments, "Run only the first N fragments (0: all)");
  cmd.add_option("--seed", a.seed, "Random weights and key subsets")->capture_default_str();
  if (!detector) return;
  cmd.add_flag("--no-tracking", a.no_tracking, "Every fragment on its own (no track queries)");
  cmd.add_option("--min-voxels", a.planes.min_voxels, "Fewest voxels of a plane in a fragment")
      ->capture_default_str();
  cmd.add_option("--plane-threshold", a.planes.plane_probability_threshold,
                 "A decoder query is a plane above this probability")
      ->capture_default_str();
  cmd.add_option("--mask-threshold", a.planes.mask_probability_threshold,
                 "A voxel is in a plane's mask above this probability")
      ->capture_default_str();
}

void check_network_options(NetworkArgs& a) {
  if (a.planes.min_voxels < 3) throw CLI::ValidationError("--min-voxels", "must be >= 3");
  if (a.max_fragments < 0) throw CLI::ValidationError("--max-fragments", "must be >= 0");
  for (const auto& [name, v] : {std::pair{"--plane-threshold", a.planes.plane_probability_threshold},
                                std::pair{"--mask-threshold", a.planes.mask_probability_threshold}})
    if (!(v > 0 && v < 1)) throw CLI::ValidationError(name, "must be in (0, 1)");
  if (!a.weights.empty() && a.random_weights)
    throw CLI::ValidationError("--weights", "excludes --random-weights");
  if (a.weights.empty() && !a.random_weights && a.config.empty()) {
    a.weights = pipeline::default_weights_path();
    if (a.weights.empty()) {
      std::cout << "WARNING: no --weights and no bundled model (looked for";
      for (const std::string& c : pipeline::default_weights_candidates()) std::cout << " " << c;
      std::cout << ")\n";
    }
  }
}

pipeline::ReconstructOptions reconstruct_options(const NetworkArgs& a) {
  pipeline::ReconstructOptions o;
  o.fragments =
      a.fragment_config.empty() ? model_config(a).fragments : host::load_fragment_config(a.fragment_config);
  o.read = layout_read_options(a.layout, a.keep_world);
  o.read.intrinsics_file = a.intrinsics_file;
  o.read.tum_camera = a.tum_camera;
  o.detector.planes = a.planes;
  o.detector.tracking = !a.no_tracking;
  o.max_fragments = size_t(a.max_fragments);
  o.seed = a.seed;
  return o;
}

pipeline::PipelineConfig model_config(const NetworkArgs& a) {
  if (a.weights.empty()) return pipeline::PipelineConfig::load(a.config.empty() ? "small" : a.config);
  const nn::CheckpointInfo info = nn::read_checkpoint_info(a.weights);
  if (info.config.empty())
    throw Error(a.weights + ": no \"config\" in the checkpoint's metadata (not a pipeline checkpoint)");
  return pipeline::PipelineConfig::from_json(info.config, a.weights);
}

std::unique_ptr<pipeline::PipelineModel> load_model(vk::Context& ctx, const NetworkArgs& a) {
  auto model = std::make_unique<pipeline::PipelineModel>(model_config(a));
  model->materialize(ctx, a.seed);
  if (a.weights.empty()) {
    std::cout << "WARNING: no --weights: the network has RANDOM weights (seed " << a.seed
              << "), so the planes below are meaningless; this run only exercises the pipeline end to end\n";
  } else {
    const nn::CheckpointInfo info = model->load(a.weights);
    std::cout << "weights: " << a.weights << " (step " << info.step << ")\n";
  }
  return model;
}

pipeline::ScenePlan plan_and_report(const NetworkArgs& a, const pipeline::ReconstructOptions& o) {
  pipeline::ScenePlan sp = pipeline::plan_reconstruction(a.dir, o);
  for (const std::string& w : sp.scene.warnings) std::cout << "warning: " << w << "\n";
  const size_t total = pipeline::fragments_to_run(sp, o);
  std::cout << a.dir << ": " << sp.scene.size() << " frames, " << sp.plan.keyframes.size() << " keyframes, "
            << sp.plan.fragments.size() << " fragments"
            << (total < sp.plan.fragments.size() ? " (running " + std::to_string(total) + ")" : "") << "\n";
  return sp;
}

nlohmann::json run_fields(const std::string& command, const NetworkArgs& a,
                          const pipeline::PipelineModel& model, double seconds) {
  return {{"command", command},
          {"scene", a.dir},
          {"weights", a.weights.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.weights)},
          {"random_weights", a.weights.empty()},
          {"seed", a.seed},
          {"config", model.config().to_json()},
          {"seconds", seconds}};
}

}  // namespace uniplane::cli
