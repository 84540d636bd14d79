// The real inference path over a whole posed video as one library call: plan the scene (keyframes,
// fragments), run every fragment through the network with the tracker (PlaneDetector), and export the
// global plane map in the user's own world frame (Scene::alignment.world_from_input). `uniplane detect`,
// `uniplane reconstruct` and training's periodic validation all call this; write_reconstruction writes the
// files detect documents (planes.json, planes.glb, planes_mesh.ply, planes.png, run.json).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "engine/vk/context.h"
#include "host/fragments/fragment_config.h"
#include "host/io/scene_reader.h"
#include "host/pipeline/pipeline.h"
#include "host/pipeline/pipeline_model.h"
#include "host/pipeline/plane_detector.h"
#include "host/planes/plane_set.h"

namespace uniplane::pipeline {

// After each fragment (run or skipped): where the run stands.
struct FragmentProgress {
  size_t index = 0;             // position among the fragments run, 0-based
  size_t total = 0;             // fragments that will be run (max_fragments applied)
  size_t views = 0;             // the fragment's keyframes
  bool skipped = false;         // fewer than 2 views: the keep rule cannot hold, nothing ran
  double elapsed_s = 0;         // wall clock of the fragments so far
  double eta_s = 0;             // remaining fragments at the mean time per fragment so far
  size_t map_planes = 0;        // planes in the global map after this fragment
  FragmentDetection detection;  // zero when skipped
};

struct ReconstructOptions {
  // Keyframes and volumes; keep_partial_tail is forced on (inference reconstructs the end of the video
  // too) and detector.map.grid_origin_m is taken from its grid_origin_m.
  host::FragmentConfig fragments;
  host::SceneReadOptions read;
  DetectorOptions detector;  // its seed is replaced by `seed`
  size_t max_fragments = 0;  // run only the first N fragments (0: all)
  uint64_t seed = 0;         // the decoder's key subsets under its cap
  std::function<void(const FragmentProgress&)> progress;
  // Called after each fragment that ran, with the whole map so far in the user's world frame (for
  // writing results online); the set is built only when this is set.
  std::function<void(const host::PlaneSet&)> on_fragment;
  // Called before each fragment that runs, with its index (per-fragment measurements start here).
  std::function<void(size_t fragment)> on_fragment_start;
};

// One fragment of the run, for reports (run.json).
struct FragmentReport {
  int fragment = 0;
  std::array<double, 3> volume_origin{0, 0, 0};  // aligned frame, metres
  std::array<double, 3> volume_size{0, 0, 0};    // metres
  size_t views = 0;
  FragmentDetection detection;
};

struct SceneReconstruction {
  std::string scene_dir;
  size_t frames = 0, keyframes = 0, fragments_planned = 0;
  host::PlaneSet planes;                  // the user's world frame (the input poses' frame)
  std::vector<int> left_out;              // map ids too small to export
  std::vector<FragmentReport> fragments;  // the fragments that ran, in order
  Eigen::Matrix4d world_from_input = Eigen::Matrix4d::Identity();  // the engine's aligned world from input
  std::vector<std::string> warnings;                               // the scene reader's
  double seconds = 0;  // wall clock of reconstruct_scene (planning, fragments, export)
};

// Reads the scene and plans its fragments with `options` (keep_partial_tail on). Throws Error naming the
// folder when it cannot be read or yields no fragment to run.
ScenePlan plan_reconstruction(const std::string& scene_dir, const ReconstructOptions& options);
// How many of the plan's fragments a run with `options` runs.
size_t fragments_to_run(const ScenePlan& plan, const ReconstructOptions& options);

// The whole video through the network (the model must be materialised and loaded; it is switched to eval
// mode). The first form plans the scene itself; the second takes a plan_reconstruction result.
SceneReconstruction reconstruct_scene(vk::Context& ctx, PipelineModel& model, const std::string& scene_dir,
                                      const ReconstructOptions& options);
SceneReconstruction reconstruct_scene(vk::Context& ctx, PipelineModel& model, const ScenePlan& plan,
                                      const ReconstructOptions& options);

// "fragment 3/7 [########............] 2.1 s, ETA 8.4 s: 9 views, ... map 12 planes".
std::string fragment_progress_line(const FragmentProgress& p);

nlohmann::json fragment_report_json(const FragmentReport& r);
// The run's facts: scene, fragments, planes, planes_left_out, frame, world_from_input, seconds.
nlohmann::json reconstruction_report(const SceneReconstruction& r);

struct ReconstructionFiles {
  std::string planes_json, planes_glb, planes_mesh, planes_png, run_json;  // png empty without planes
};
// Creates out_dir if needed; writes planes.json, planes.glb, planes_mesh.ply, planes.png (when there are
// planes) and run.json (reconstruction_report with `run_fields` merged over it, e.g. command and weights),
// each atomically. Throws Error naming the file that could not be written.
ReconstructionFiles write_reconstruction(const std::string& out_dir, const SceneReconstruction& r,
                                         const nlohmann::json& run_fields = nlohmann::json::object());

nlohmann::json matrix_json(const Eigen::Matrix4d& m);  // row by row

}  // namespace uniplane::pipeline
