#include "host/pipeline/scene_reconstruction.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "engine/util/error.h"
#include "host/export/ply_mesh.h"
#include "host/fragments/fragment_occupancy.h"
#include "host/gt/plane_outputs.h"
#include "host/gt/plane_render.h"
#include "host/util/atomic_file.h"

namespace uniplane::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string seconds_text(double s) {
  char b[32];
  std::snprintf(b, sizeof b, s < 10 ? "%.1f s" : "%.0f s", s);
  return b;
}

host::FragmentConfig inference_fragments(const ReconstructOptions& o) {
  host::FragmentConfig fc = o.fragments;
  fc.keep_partial_tail = true;  // inference: the end of the video is reconstructed too
  return fc;
}

}  // namespace

ScenePlan plan_reconstruction(const std::string& scene_dir, const ReconstructOptions& options) {
  ScenePlan sp = plan_scene(scene_dir, options.read, inference_fragments(options));
  if (fragments_to_run(sp, options) == 0)
    throw Error(scene_dir + ": no fragment to run (" + std::to_string(sp.plan.keyframes.size()) +
                " keyframes; a fragment needs at least 2 views)");
  return sp;
}

size_t fragments_to_run(const ScenePlan& plan, const ReconstructOptions& options) {
  const size_t n = plan.plan.fragments.size();
  return options.max_fragments > 0 ? std::min(n, options.max_fragments) : n;
}

SceneReconstruction reconstruct_scene(vk::Context& ctx, PipelineModel& model, const std::string& scene_dir,
                                      const ReconstructOptions& options) {
  const auto start = Clock::now();
  SceneReconstruction r = reconstruct_scene(ctx, model, plan_reconstruction(scene_dir, options), options);
  r.seconds = since(start);
  return r;
}

SceneReconstruction reconstruct_scene(vk::Context& ctx, PipelineModel& model, const ScenePlan& sp,
                                      const ReconstructOptions& options) {
  const auto start = Clock::now();
  const size_t total = fragments_to_run(sp, options);
  if (total == 0)
    throw Error(sp.scene.root + ": no fragment to run (" + std::to_string(sp.plan.keyframes.size()) +
                " keyframes; a fragment needs at least 2 views)");
  SceneReconstruction r;
  r.scene_dir = sp.scene.root;
  r.frames = sp.scene.size();
  r.keyframes = sp.plan.keyframes.size();
  r.fragments_planned = sp.plan.fragments.size();
  r.world_from_input = sp.scene.alignment.world_from_input;
  r.warnings = sp.scene.warnings;

  const host::FragmentConfig fc = inference_fragments(options);
  DetectorOptions o = options.detector;
  o.map.grid_origin_m = Eigen::Vector3d(fc.grid_origin_m[0], fc.grid_origin_m[1], fc.grid_origin_m[2]);
  o.seed = options.seed;
  PlaneDetector detector(ctx, model, o);
  const host::PlaneMapExportOptions export_to_input = export_options(sp.scene);
  const int width = int(model.config().backbone.width), height = int(model.config().backbone.height);
  double elapsed_s = 0;
  for (size_t f = 0; f < total; ++f) {
    const host::Fragment& fragment = sp.plan.fragments[f];
    FragmentProgress p;
    p.index = f;
    p.total = total;
    p.views = fragment.frames.size();
    p.skipped = fragment.frames.size() < 2;
    if (!p.skipped) {
      if (options.on_fragment_start) options.on_fragment_start(f);
      const auto t0 = Clock::now();
      FragmentInputs inputs = scene_fragment_inputs(ctx, sp.scene, fragment, width, height);
      if (o.on_stage_end) o.on_stage_end("inputs");
      p.detection = detector.add_fragment(int(f), std::move(inputs));
      elapsed_s += since(t0);
      const ops::FragmentGrid grid = host::fragment_grid(fragment);
      FragmentReport fr;
      fr.fragment = int(f);
      fr.volume_origin = grid.origin;
      for (int a = 0; a < 3; ++a) fr.volume_size[size_t(a)] = grid.dims[size_t(a)] * grid.voxel_size;
      fr.views = fragment.frames.size();
      fr.detection = p.detection;
      r.fragments.push_back(fr);
      if (options.on_fragment) options.on_fragment(detector.map().to_plane_set(export_to_input));
    }
    p.elapsed_s = elapsed_s;
    p.eta_s = elapsed_s / double(f + 1) * double(total - f - 1);
    p.map_planes = detector.map().planes().size();
    if (options.progress) options.progress(p);
  }
  r.planes = detector.map().to_plane_set(export_to_input, &r.left_out);
  r.seconds = since(start);
  return r;
}

std::string fragment_progress_line(const FragmentProgress& p) {
  const std::string position = "fragment " + std::to_string(p.index + 1) + "/" + std::to_string(p.total);
  if (p.skipped) return position + ": skipped (" + std::to_string(p.views) + " view; the keep rule needs 2)";
  const size_t filled = p.total > 0 ? 20 * (p.index + 1) / p.total : 20;
  const FragmentDetection& d = p.detection;
  return position + " [" + std::string(filled, '#') + std::string(20 - filled, '.') + "] " +
         seconds_text(d.ms / 1e3) + ", ETA " + seconds_text(p.eta_s) + ": " + std::to_string(p.views) +
         " views, " + std::to_string(d.voxels) + " voxels, " + std::to_string(d.keys) + " keys, " +
         std::to_string(d.track_queries) + " track queries, " + std::to_string(d.planes) + " planes (" +
         std::to_string(d.tracked) + " tracked, " + std::to_string(d.geometric) + " merged, " +
         std::to_string(d.created) + " new); map " + std::to_string(p.map_planes) + " planes";
}

nlohmann::json fragment_report_json(const FragmentReport& r) {
  const FragmentDetection& d = r.detection;
  return {{"fragment", r.fragment},
          {"volume_origin", r.volume_origin},  // aligned frame, metres
          {"volume_size", r.volume_size},
          {"views", r.views},
          {"voxels", d.voxels},
          {"keys", d.keys},
          {"track_queries", d.track_queries},
          {"planes", d.planes},
          {"tracked", d.tracked},
          {"merged", d.geometric},
          {"created", d.created},
          {"ms", d.ms},
          {"backbone_ms", d.timings.backbone_ms},
          {"decoder_ms", d.timings.decoder_ms}};
}

nlohmann::json matrix_json(const Eigen::Matrix4d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2), m(i, 3)});
  return rows;
}

nlohmann::json reconstruction_report(const SceneReconstruction& r) {
  nlohmann::json fragments = nlohmann::json::array();
  for (const FragmentReport& f : r.fragments) fragments.push_back(fragment_report_json(f));
  return {{"scene", r.scene_dir},
          {"frames", r.frames},
          {"keyframes", r.keyframes},
          {"fragments_planned", r.fragments_planned},
          {"fragments", fragments},
          {"planes", r.planes.planes.size()},
          {"planes_left_out", r.left_out.size()},
          {"frame", "input world (the pose files' frame)"},
          {"world_from_input", matrix_json(r.world_from_input)},
          {"seconds", r.seconds}};
}

ReconstructionFiles write_reconstruction(const std::string& out_dir, const SceneReconstruction& r,
                                         const nlohmann::json& run_fields) {
  const host::PlaneOutputFiles planes = host::write_plane_outputs(out_dir, r.planes, host::PlyMesh{});
  ReconstructionFiles files;
  files.planes_json = planes.planes_json;
  files.planes_glb = planes.planes_glb;
  files.planes_mesh = planes.planes_mesh;
  if (!r.planes.planes.empty()) {
    files.planes_png = (std::filesystem::path(out_dir) / "planes.png").string();
    host::render_planes_png(files.planes_png, r.planes, {});
  }
  nlohmann::json run = reconstruction_report(r);
  if (!run_fields.is_object()) throw Error(out_dir + ": run.json fields must be a JSON object");
  for (const auto& [key, value] : run_fields.items()) run[key] = value;
  files.run_json = (std::filesystem::path(out_dir) / "run.json").string();
  host::write_file_atomically(files.run_json, run.dump(2) + "\n");
  return files;
}

}  // namespace uniplane::pipeline
