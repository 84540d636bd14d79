// `uniplane profile SCENE`: `reconstruct`'s inference path with the GPU profiler on. Prints a per-shader
// table (calls, ms, GFLOP/s and GB/s from the FLOPs and bytes the ops declare, '-' where an op declares
// none), the peak device memory of every pipeline stage (inputs, backbone, coarse_to_fine, decoder,
// planes), and writes a Chrome trace (dispatches on one track, stages on another). With the global
// --shader-dir DIR, edited GLSL from DIR replaces the embedded shaders it names, so a shader can be
// changed and measured without a rebuild; the shaders taken from DIR are listed with their SPIR-V hash.
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>

#include "engine/util/error.h"
#include "engine/vk/pipeline_cache.h"
#include "engine/vk/profiler.h"
#include "host/cli/commands.h"
#include "host/cli/network_options.h"
#include "host/pipeline/scene_reconstruction.h"

namespace uniplane::cli {

namespace {

struct ProfileArgs {
  NetworkArgs net;
  std::string trace = "uniplane-profile.json";
  std::string by = "shader";
};

struct StageRow {
  size_t calls = 0, dispatches = 0;
  double gpu_ms = 0;
  uint64_t peak_used = 0, peak_reserved = 0;
};

double mib(uint64_t bytes) {
  return double(bytes) / double(1 << 20);
}

std::string stage_table(const std::vector<vk::ProfiledRegion>& regions,
                        const std::vector<vk::ProfiledDispatch>& events) {
  std::vector<std::string> order;
  std::map<std::string, StageRow> rows;
  for (const vk::ProfiledRegion& r : regions) {
    if (!rows.count(r.name)) order.push_back(r.name);
    StageRow& s = rows[r.name];
    ++s.calls;
    s.dispatches += r.end - r.first;
    for (size_t i = r.first; i < r.end && i < events.size(); ++i) s.gpu_ms += events[i].ms();
    s.peak_used = std::max(s.peak_used, r.peak_used_bytes);
    s.peak_reserved = std::max(s.peak_reserved, r.peak_reserved_bytes);
  }
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-16s %10s %10s %11s %15s %15s\n", "stage", "fragments", "dispatches",
                "GPU ms", "peak in use MiB", "peak held MiB");
  out += line;
  for (const std::string& name : order) {
    const StageRow& s = rows[name];
    std::snprintf(line, sizeof line, "%-16s %10zu %10zu %11.3f %15.1f %15.1f\n", name.c_str(), s.calls,
                  s.dispatches, s.gpu_ms, mib(s.peak_used), mib(s.peak_reserved));
    out += line;
  }
  return out;
}

void run_profile(const ProfileArgs& a, const GlobalOptions& g) {
  pipeline::ReconstructOptions o = reconstruct_options(a.net);
  const pipeline::ScenePlan sp = plan_and_report(a.net, o);
  vk::ContextOptions co = context_options(g);
  co.profile = true;
  vk::Context ctx(co);
  const std::unique_ptr<pipeline::PipelineModel> model = load_model(ctx, a.net);
  vk::Profiler& profiler = *ctx.profiler();
  profiler.clear();  // the model's upload and set-up are not part of any fragment
  size_t first = 0;
  o.on_fragment_start = [&](size_t) {
    first = profiler.event_count();
    ctx.memory().reset_peaks();
  };
  o.detector.on_stage_end = [&](const char* stage) {
    const vk::MemoryStats m = ctx.memory().stats();
    const size_t end = profiler.event_count();
    profiler.add_region({stage, first, end, m.peak_used_bytes, m.peak_reserved_bytes});
    first = end;
    ctx.memory().reset_peaks();
  };
  o.progress = [&](const pipeline::FragmentProgress& p) {
    std::cout << pipeline::fragment_progress_line(p) << std::endl;
  };
  const pipeline::SceneReconstruction r = pipeline::reconstruct_scene(ctx, *model, sp, o);

  const auto events = profiler.events();
  const vk::ProfileGroup by = a.by == "op" ? vk::ProfileGroup::op : vk::ProfileGroup::shader;
  std::cout << "\nGPU time per " << a.by << " over " << r.fragments.size() << " fragments ("
            << ctx.caps().name << "):\n"
            << profiler.format_table(by);
  std::cout << "\nper stage (peaks: device memory in use by tensors, and held as VkDeviceMemory):\n"
            << stage_table(profiler.regions(), events);
  const auto overrides = ctx.pipelines().shader_overrides();
  if (!g.shader_dir.empty()) {
    std::cout << "\nshaders from " << g.shader_dir << ": " << (overrides.empty() ? "none used" : "") << "\n";
    for (const vk::ShaderOverrideInfo& s : overrides) {
      char hash[32];
      std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(s.spirv_hash));
      std::cout << "  " << s.name << " <- " << s.path << " (SPIR-V " << hash
                << (s.same_as_embedded ? ", same as embedded" : ", differs from embedded") << ")\n";
    }
  }
  profiler.write_chrome_trace(a.trace);
  std::cout << "trace: " << events.size() << " dispatches, " << profiler.regions().size()
            << " stages written to " << a.trace << " (ui.perfetto.dev, chrome://tracing)\n";
}

}  // namespace

void add_profile_command(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand(
      "profile",
      "reconstruct's inference path with GPU timestamps: per-shader table, peak device memory per stage, "
      "Chrome trace; --shader-dir DIR measures edited GLSL without a rebuild");
  auto a = std::make_shared<ProfileArgs>();
  add_network_options(*cmd, a->net);
  cmd->add_option("--trace", a->trace, "Chrome-trace JSON to write")->capture_default_str();
  cmd->add_option("--by", a->by, "Table rows: shader or op")
      ->check(CLI::IsMember({"shader", "op"}))
      ->capture_default_str();
  cmd->callback([a, &g] {
    check_network_options(a->net);
    run_profile(*a, g);
  });
}

}  // namespace uniplane::cli
