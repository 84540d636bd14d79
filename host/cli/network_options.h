// Options shared by the commands that run the network over a posed video (`detect`, `reconstruct`):
// weights or a config, keyframe and volume parameters, scene reading, tracking, seeds; and the model
// they name, materialised and loaded.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/vk/context.h"
#include "host/pipeline/pipeline_model.h"
#include "host/pipeline/scene_reconstruction.h"
#include "host/planes/planes_from_masks.h"

namespace uniplane::cli {

struct NetworkArgs {
  // config empty: the bundled model when there is one (weights and config from its file), else random
  // weights of the small preset; a config given (or random_weights) means random weights of it.
  std::string dir, weights, config, fragment_config, layout, intrinsics_file, tum_camera;
  bool keep_world = false, no_tracking = false, random_weights = false;
  int max_fragments = 0;
  uint64_t seed = 0;
  host::PlanesFromMasksOptions planes;
};

// Adds the scene argument and every option above to `cmd`; without `detector`, leaves out the plane
// detector's (--no-tracking, --min-voxels); without `scene_argument`, the scene folder (commands that take
// their scenes from elsewhere set NetworkArgs::dir per scene).
void add_network_options(CLI::App& cmd, NetworkArgs& a, bool detector = true, bool scene_argument = true);
// Checks the values (CLI::ValidationError naming the option), then fills in the bundled model's path
// when no weights, no config and no --random-weights were given (pipeline::default_weights_path()),
// printing where it looked when there is none.
void check_network_options(NetworkArgs& a);
// The library options the arguments stand for (no callbacks set); the fragments are the model's own
// (PipelineConfig::fragments) unless --fragment-config names a file.
pipeline::ReconstructOptions reconstruct_options(const NetworkArgs& a);
// The network: the checkpoint's own config when weights are given, else the named preset or JSON file.
pipeline::PipelineConfig model_config(const NetworkArgs& a);

// The model, materialised with seed a.seed and loaded from a.weights; without weights it prints the loud
// random-weights warning. Prints "weights: FILE (step N)" otherwise.
std::unique_ptr<pipeline::PipelineModel> load_model(vk::Context& ctx, const NetworkArgs& a);

// Reads and plans the scene for `o` (pipeline::plan_reconstruction), printing the reader's warnings and
// "DIR: N frames, K keyframes, F fragments (running M)".
pipeline::ScenePlan plan_and_report(const NetworkArgs& a, const pipeline::ReconstructOptions& o);

// The run.json fields every network command adds: command, scene, weights, random_weights, seed, config,
// seconds.
nlohmann::json run_fields(const std::string& command, const NetworkArgs& a,
                          const pipeline::PipelineModel& model, double seconds);

}  // namespace uniplane::cli
