// `uniplane batch MANIFEST --out DIR [--shard i/n]`: `reconstruct` over the scenes of one shard of a
// manifest (host/batch/batch_manifest.h), one result folder per scene, resumable (host/batch/batch_run.h);
// a summary table (also DIR/summary-shard-I-of-N.tsv) and, for the scenes the manifest gives GT for,
// `uniplane eval`'s table (DIR/eval-shard-I-of-N.json). One device and one model serve every scene; the
// device memory after and at the peak of every fragment is printed and kept in run.json, so a long video
// shows whether memory stays flat.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "engine/util/error.h"
#include "host/batch/batch_manifest.h"
#include "host/batch/batch_run.h"
#include "host/cli/commands.h"
#include "host/cli/network_options.h"
#include "host/eval/eval_report.h"
#include "host/pipeline/reconstruction_previews.h"
#include "host/pipeline/scene_reconstruction.h"
#include "host/util/atomic_file.h"

namespace uniplane::cli {

namespace {

namespace fs = std::filesystem;

struct BatchArgs {
  NetworkArgs net;
  std::string manifest, out, shard = "0/1";
  bool no_previews = false;
};

std::string mib(uint64_t bytes) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f MiB", double(bytes) / double(1 << 20));
  return b;
}

// One scene through reconstruct's library calls into `partial`.
host::BatchRow run_scene(vk::Context& ctx, pipeline::PipelineModel& model, const BatchArgs& a,
                         const host::Shard& shard, const host::BatchScene& scene,
                         const std::string& partial) {
  NetworkArgs na = a.net;
  na.dir = scene.scene_dir;
  pipeline::ReconstructOptions o = reconstruct_options(na);
  nlohmann::json memory = nlohmann::json::array();
  host::BatchRow row;
  o.on_fragment_start = [&ctx](size_t) { ctx.memory().reset_peaks(); };
  o.progress = [&](const pipeline::FragmentProgress& p) {
    const vk::MemoryStats m = ctx.memory().stats();
    std::cout << pipeline::fragment_progress_line(p) << std::endl;
    if (p.skipped) return;
    row.peak_used_bytes = std::max(row.peak_used_bytes, m.peak_used_bytes);
    row.peak_reserved_bytes = std::max(row.peak_reserved_bytes, m.peak_reserved_bytes);
    std::cout << "  device memory: fragment peak " << mib(m.peak_used_bytes) << " in use, "
              << mib(m.peak_reserved_bytes) << " held; after it " << mib(m.used_bytes)
              << " in use; scene peak " << mib(row.peak_used_bytes) << std::endl;
    memory.push_back({{"fragment", p.index},
                      {"peak_used_bytes", m.peak_used_bytes},
                      {"peak_reserved_bytes", m.peak_reserved_bytes},
                      {"used_bytes_after", m.used_bytes},
                      {"reserved_bytes_after", m.reserved_bytes}});
  };
  const pipeline::ScenePlan sp = plan_and_report(na, o);
  const pipeline::SceneReconstruction r = pipeline::reconstruct_scene(ctx, model, sp, o);
  nlohmann::json fields = run_fields("batch", na, model, r.seconds);
  fields["batch"] = {{"manifest", a.manifest},
                     {"line", scene.line},
                     {"name", scene.name},
                     {"shard", host::shard_tag(shard)},
                     {"gt", scene.gt_dir.empty() ? nlohmann::json(nullptr) : nlohmann::json(scene.gt_dir)}};
  fields["device_memory"] = memory;
  pipeline::write_reconstruction(partial, r, fields);
  if (!a.no_previews) pipeline::write_reconstruction_previews(partial, sp, r, {});
  row.frames = r.frames;
  row.fragments = r.fragments.size();
  row.planes = r.planes.planes.size();
  return row;
}

// `uniplane eval` over the shard's results that have GT.
void evaluate_results(const host::BatchManifest& m, const std::vector<host::BatchRow>& rows,
                      const std::string& out, const host::Shard& shard) {
  std::vector<host::SceneInput> inputs;
  for (const host::BatchRow& r : rows) {
    const host::BatchScene& s = m.scenes[r.position];
    if (r.status != host::BatchStatus::failed && !s.gt_dir.empty())
      inputs.push_back({s.name, host::result_dir(out, s.name), s.gt_dir});
  }
  if (inputs.empty()) return;
  host::GeometryOptions geometry;
  std::vector<host::SceneEval> results;
  std::string manifest_text = "# NAME PRED GT (uniplane eval --manifest)\n";
  for (const host::SceneInput& s : inputs) {
    results.push_back(host::evaluate_scene(s, geometry));
    manifest_text += s.name + " " + fs::absolute(s.pred).string() + " " + fs::absolute(s.gt).string() + "\n";
  }
  const std::string tag = host::shard_tag(shard);
  const std::string json = (fs::path(out) / ("eval-" + tag + ".json")).string();
  const std::string list = (fs::path(out) / ("eval-" + tag + ".txt")).string();
  host::write_file_atomically(json, host::eval_to_json(results, geometry).dump(2) + "\n");
  host::write_file_atomically(list, manifest_text);
  std::cout << "\neval (" << results.size() << " scenes with GT):\n"
            << host::format_eval_table(results) << "eval results written to " << json << " (scenes: " << list
            << ")\n";
}

void run_batch_command(const BatchArgs& a, const GlobalOptions& g) {
  const host::Shard shard = host::parse_shard(a.shard);
  const host::BatchManifest manifest = host::read_batch_manifest(a.manifest);
  const size_t mine = host::shard_scenes(manifest.scenes.size(), shard).size();
  std::cout << a.manifest << ": " << manifest.scenes.size() << " scenes; shard " << shard.index << "/"
            << shard.count << " runs " << mine << " of them into " << a.out << "\n";
  if (mine == 0) return;
  // The device and the model are made for the first scene that runs (a resumed shard may have none left).
  std::unique_ptr<vk::Context> ctx;
  std::unique_ptr<pipeline::PipelineModel> model;
  const std::vector<host::BatchRow> rows = host::run_batch(
      manifest, shard, a.out,
      [&](const host::BatchScene& s, const std::string& partial) {
        if (!ctx) ctx = std::make_unique<vk::Context>(context_options(g));
        if (!model) model = load_model(*ctx, a.net);
        return run_scene(*ctx, *model, a, shard, s, partial);
      },
      [](const std::string& line) { std::cout << line << std::endl; });
  const std::string summary = (fs::path(a.out) / ("summary-" + host::shard_tag(shard) + ".tsv")).string();
  host::write_file_atomically(summary, host::batch_table_tsv(rows));
  std::cout << "\n" << host::format_batch_table(rows) << "summary written to " << summary << "\n";
  evaluate_results(manifest, rows, a.out, shard);
  std::string failed;
  size_t failures = 0;
  for (const host::BatchRow& r : rows)
    if (r.status == host::BatchStatus::failed) failed += " " + r.name, ++failures;
  if (failures > 0)
    throw Error(std::to_string(failures) + " of " + std::to_string(rows.size()) +
                " scenes failed (their folders were not written; rerun to retry):" + failed);
}

}  // namespace

void add_batch_command(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand(
      "batch",
      "reconstruct over the scenes of a manifest (\"NAME SCENE_DIR [GT_DIR]\" per line), one shard of it: "
      "one result folder per scene, done scenes skipped, a summary table and eval where GT is given");
  auto a = std::make_shared<BatchArgs>();
  cmd->add_option("manifest", a->manifest, "Manifest: \"NAME SCENE_DIR [GT_DIR]\" per line, '#' comments")
      ->required();
  add_network_options(*cmd, a->net, true, false);
  cmd->add_option("-o,--out", a->out, "Output folder: DIR/NAME per scene")->required();
  cmd->add_option(
         "--shard", a->shard,
         "i/n: run the scenes j with j mod n == i (Slurm: $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT; "
         "Kubernetes indexed jobs: $JOB_COMPLETION_INDEX/<completions>)")
      ->capture_default_str();
  cmd->add_flag("--no-previews", a->no_previews, "No preview pictures (plan.png, keyframe overlays)");
  cmd->callback([a, &g] {
    check_network_options(a->net);
    run_batch_command(*a, g);
  });
}

}  // namespace uniplane::cli
