#include "tools/bench/train_step_bench.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <utility>
#include <vector>

#include "engine/nn/optimizer.h"
#include "engine/util/error.h"
#include "engine/vk/profiler.h"
#include "host/pipeline/pipeline_model.h"
#include "host/training/train_config.h"
#include "host/training/train_step.h"
#include "host/training/trainer.h"
#include "tools/bench/bench_util.h"

namespace uniplane::bench {

namespace {

using host::training::StepObserver;
using host::training::StepResult;

// Rows in first-seen order, each with one value per timed step.
struct WallRows {
  std::vector<std::string> order;
  std::map<std::string, std::vector<double>> values;
  void add(const std::string& row, double ms) {
    if (!values.count(row)) order.push_back(row);
    values[row].push_back(ms);
  }
};

void add_step_rows(WallRows& rows, const StepResult& r) {
  const pipeline::StageTimings& s = r.stages;
  double staged = s.backbone_ms;
  rows.add("forward: backbone", s.backbone_ms);
  for (size_t l = 0; l < s.levels.size(); ++l) {
    const std::string level = "forward: level " + std::to_string(l) + " ";
    const double input = l < s.level_input_ms.size() ? s.level_input_ms[l] : 0.0;
    rows.add(level + "input (split, back-projection)", input);
    rows.add(level + "kernel maps", s.levels[l].maps_ms);
    rows.add(level + "U-Net", s.levels[l].unet_ms);
    rows.add(level + "heads", s.levels[l].heads_ms);
    staged += input + s.levels[l].maps_ms + s.levels[l].unet_ms + s.levels[l].heads_ms;
  }
  rows.add("forward: keys + decoder", s.decoder_ms);
  rows.add("targets (host)", r.targets_ms);
  rows.add("losses + backward (one submission)", r.backward_ms);
  rows.add("optimizer (AdamW)", r.update_ms);
  staged += s.decoder_ms + r.targets_ms + r.backward_ms + r.update_ms;
  rows.add("host work and waits between stages", std::max(0.0, r.ms - staged));
  rows.add("step", r.ms);
}

struct DeviceSpan {
  std::string name;
  size_t first = 0, end = 0;
};

struct SpanFigures {
  double ms = 0, flops = 0, bytes = 0;
  size_t dispatches = 0;
};

SpanFigures figures(const std::vector<vk::ProfiledDispatch>& events, const DeviceSpan& s) {
  SpanFigures f;
  for (size_t i = s.first; i < s.end && i < events.size(); ++i) {
    f.ms += events[i].ms();
    f.flops += events[i].flops;
    f.bytes += events[i].bytes;
    ++f.dispatches;
  }
  return f;
}

nn::AdamW make_adamw(pipeline::PipelineModel& model, const host::training::TrainConfig& c) {
  nn::AdamWOptions ao;
  ao.weight_decay = c.weight_decay;
  ao.clip.max_norm = c.clip_norm;
  ao.clip.track_norm = true;
  return nn::AdamW(model.arena(), ao);
}

// The device spans of one profiled single-fragment step, from the observer's stage ends (profiler event
// counts) and the backward recorder's marks (its dispatch counts).
std::vector<DeviceSpan> device_spans(const std::vector<std::pair<std::string, size_t>>& ends,
                                     std::vector<std::pair<std::string, uint32_t>> marks) {
  std::map<std::string, size_t> at;
  for (const auto& [stage, count] : ends) at[stage] = count;
  for (const char* s : {"backbone", "coarse_to_fine", "decoder", "targets", "backward", "update"})
    if (!at.count(s)) throw Error(std::string("bench train-step: the step reported no end of '") + s + "'");
  std::vector<DeviceSpan> spans = {
      {"forward: backbone", 0, at["backbone"]},
      {"forward: coarse to fine (all levels)", at["backbone"], at["coarse_to_fine"]},
      {"forward: keys + decoder", at["coarse_to_fine"], at["decoder"]},
      {"targets (host)", at["decoder"], at["targets"]}};
  // The backward recorder's dispatches are the last `end` ones of its submission; dispatches before them
  // in that span came from the losses' own submissions (matching reads the predictions).
  std::stable_sort(marks.begin(), marks.end(),
                   [](const auto& a, const auto& b) { return a.second < b.second; });
  uint32_t total = 0;
  for (const auto& [span, n] : marks)
    if (span == "end") total = n;
  const size_t rec_end = at["backward"];
  if (total > rec_end - at["targets"])
    throw Error("bench train-step: the backward recorder's dispatches do not fit its submission");
  const size_t rec_first = rec_end - total;
  spans.push_back({"losses: other submissions", at["targets"], rec_first});
  std::string name = "zero gradients";
  size_t from = rec_first;
  for (const auto& [span, n] : marks) {
    spans.push_back({name, from, rec_first + n});
    name = span;
    from = rec_first + n;
  }
  spans.push_back({"optimizer (AdamW)", rec_end, at["update"]});
  return spans;
}

}  // namespace

TrainStepBenchResult run_train_step_bench(const vk::ContextOptions& device, const TrainStepBenchOptions& o,
                                          std::ostream& out) {
  if (o.steps < 1 || o.warmup < 0) throw Error("bench train-step: --steps must be >= 1 and --warmup >= 0");
  host::training::TrainConfig c = host::training::TrainConfig::load(o.config);
  c.pair_fraction = 0;  // single fragments: the backward split by stage needs one tape
  const host::training::DataSpec data;
  const host::training::SynthSampleOptions so = host::training::synth_sample_options(c, data);
  TrainStepBenchResult result;
  char line[512];

  vk::ContextOptions plain = device;
  plain.profile = false;
  WallRows rows;
  host::training::FragmentSample sample;
  {
    vk::Context ctx(plain);
    sample = host::training::make_synth_sample(ctx, so, o.scene_seed, o.seed, 1);
    pipeline::PipelineModel model(c.model);
    model.materialize(ctx, o.seed);
    nn::AdamW adamw = make_adamw(model, c);
    const auto& f = c.model.fragments;
    std::snprintf(line, sizeof line,
                  "train-step: config %s, %dx%d images, %d views, %lldx%lldx%lld voxels at %.0f cm, %lld "
                  "parameters, on %s\n",
                  c.model_name.c_str(), int(c.model.backbone.width), int(c.model.backbone.height),
                  int(f.views_per_fragment), static_cast<long long>(f.volume_voxels[0]),
                  static_cast<long long>(f.volume_voxels[1]), static_cast<long long>(f.volume_voxels[2]),
                  f.voxel_size_m * 100, static_cast<long long>(model.arena().numel()),
                  ctx.caps().name.c_str());
    out << line;
    for (int i = 0; i < o.warmup + o.steps; ++i) {
      const StepResult r = host::training::train_step(ctx, model, adamw, c, sample, i, c.lr);
      std::snprintf(line, sizeof line, "step %d%s: %.1f ms (%lld finest voxels, %lld keys, %d GT planes)\n",
                    i + 1, i < o.warmup ? " (warm-up)" : "", r.ms, static_cast<long long>(r.voxels),
                    static_cast<long long>(r.keys), r.gt_planes);
      out << line << std::flush;
      if (i < o.warmup) continue;
      add_step_rows(rows, r);
      result.voxels = r.voxels;
      result.keys = r.keys;
    }
  }
  result.step_ms = median(rows.values["step"]);
  out << "\nwall time per stage, median of " << o.steps << " step(s), profiler off:\n";
  std::snprintf(line, sizeof line, "%-48s %10s %7s\n", "stage", "ms", "share");
  out << line;
  for (const std::string& row : rows.order) {
    const double ms = median(rows.values[row]);
    std::snprintf(line, sizeof line, "%-48s %10.1f %6.1f%%\n", row.c_str(), ms,
                  100.0 * ms / std::max(result.step_ms, 1e-9));
    out << line;
  }
  if (!o.profile) return result;

  vk::ContextOptions profiled = device;
  profiled.profile = true;
  vk::Context ctx(profiled);
  pipeline::PipelineModel model(c.model);
  model.materialize(ctx, o.seed);
  nn::AdamW adamw = make_adamw(model, c);
  vk::Profiler& profiler = *ctx.profiler();
  // The weights' initialisation and a warm-up step (first-use work of pipelines, caches and blocks on this
  // context) are not part of the profiled step.
  if (o.warmup > 0) host::training::train_step(ctx, model, adamw, c, sample, 0, c.lr);
  profiler.clear();
  std::vector<std::pair<std::string, size_t>> ends;
  std::vector<std::pair<std::string, uint32_t>> marks;
  StepObserver observer;
  observer.on_stage_end = [&](const char* stage) { ends.push_back({stage, profiler.event_count()}); };
  observer.on_recorded = [&](const std::string& span, uint32_t n) { marks.push_back({span, n}); };
  const double profiled_ms =
      host::training::train_step(ctx, model, adamw, c, sample, o.warmup > 0 ? 1 : 0, c.lr, &observer).ms;
  const std::vector<vk::ProfiledDispatch> events = profiler.events();
  const std::vector<DeviceSpan> spans = device_spans(ends, marks);

  out << "\ndevice time per stage, one step with the profiler on (dispatches serialised):\n";
  std::snprintf(line, sizeof line, "%-48s %10s %11s %9s %8s %10s %7s\n", "stage", "device ms", "dispatches",
                "GFLOP", "GB", "GFLOP/s", "share");
  out << line;
  SpanFigures total;
  for (const DeviceSpan& s : spans) total.ms += figures(events, s).ms;
  for (const DeviceSpan& s : spans) {
    const SpanFigures f = figures(events, s);
    total.flops += f.flops;
    total.bytes += f.bytes;
    total.dispatches += f.dispatches;
    const std::string gflops = f.ms > 0 && f.flops > 0 ? fmt("%10.2f", f.flops / (f.ms * 1e6)) : "         -";
    std::snprintf(line, sizeof line, "%-48s %10.1f %11zu %9.2f %8.3f %s %6.1f%%\n", s.name.c_str(), f.ms,
                  f.dispatches, f.flops * 1e-9, f.bytes * 1e-9, gflops.c_str(),
                  100.0 * f.ms / std::max(total.ms, 1e-9));
    out << line;
  }
  result.device_ms = total.ms;
  result.dispatches = total.dispatches;
  // Idle against the profiled step's own wall time: timestamps after every dispatch serialise them, so
  // its device time is not comparable with the unprofiled step's wall.
  result.idle_share = std::max(0.0, 1.0 - total.ms / std::max(profiled_ms, 1e-9));
  std::snprintf(line, sizeof line,
                "%-48s %10.1f %11zu %9.2f %8.3f %s\n(GFLOP and GB: what the dispatches declare)\n\nstep: "
                "%.1f ms wall (median, profiler off); the profiled step: %.1f ms "
                "wall, %.1f ms device time in %zu dispatches: the device is idle %.1f%% of it (host work, "
                "waits, transfers)\n",
                "total", total.ms, total.dispatches, total.flops * 1e-9, total.bytes * 1e-9,
                total.ms > 0 ? fmt("%10.2f", total.flops / (total.ms * 1e6)).c_str() : "         -",
                result.step_ms, profiled_ms, total.ms, total.dispatches, 100.0 * result.idle_share);
  out << line;
  if (o.top_ops > 0) {
    std::vector<vk::ProfileRow> table = profiler.table(vk::ProfileGroup::op);
    out << "\nthe step's " << std::min<size_t>(table.size(), size_t(o.top_ops)) << " costliest ops of "
        << table.size() << ":\n";
    std::snprintf(line, sizeof line, "%-40s %8s %10s %9s %9s %7s\n", "op", "calls", "ms", "GFLOP/s", "GB/s",
                  "share");
    out << line;
    for (size_t i = 0; i < table.size() && i < size_t(o.top_ops); ++i) {
      const vk::ProfileRow& r = table[i];
      const std::string gf = r.flops_known ? fmt("%9.2f", r.gflops()) : "        -";
      const std::string gb = r.bytes_known ? fmt("%9.2f", r.gbps()) : "        -";
      std::snprintf(line, sizeof line, "%-40s %8llu %10.1f %s %s %6.1f%%\n", r.name.substr(0, 40).c_str(),
                    static_cast<unsigned long long>(r.calls), r.total_ms, gf.c_str(), gb.c_str(),
                    100.0 * r.total_ms / std::max(total.ms, 1e-9));
      out << line;
    }
  }
  return result;
}

}  // namespace uniplane::bench
