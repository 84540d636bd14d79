#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "engine/vk/error.h"
#include "engine/vk/profiler.h"
#include "host/cli/commands.h"

namespace uniplane::cli {

void add_global_options(CLI::App& app, GlobalOptions& g) {
  app.fallthrough();  // global options may also follow the subcommand
  app.add_option("--device", g.device,
                 "Vulkan device: index or name substring (default: discrete > integrated > CPU)");
  app.add_flag("--validation", g.validation,
               "Enable the Khronos validation layer (its core checks and synchronisation validation)");
  app.add_option("--profile", g.profile,
                 "Write per-dispatch GPU timings as Chrome-trace JSON (Perfetto) to this file");
  app.add_option("--cache-dir", g.cache_dir,
                 "Pipeline cache directory (default: $XDG_CACHE_HOME/uniplane or ~/.cache/uniplane)");
  app.add_flag("--no-cache", g.no_cache, "Do not read or write the pipeline cache");
  app.add_option("--kernels", g.kernels, "Shader formulations: auto (by device type), cpu or gpu")
      ->check(CLI::IsMember({"auto", "cpu", "gpu"}));
  app.add_option("--shader-dir", g.shader_dir,
                 "Edited GLSL compiled at run time in place of the embedded SPIR-V: DIR/<name>.comp "
                 "replaces shader <name> (e.g. DIR/elementwise/unary.comp); its interface must not change");
}

vk::ContextOptions context_options(const GlobalOptions& g) {
  vk::ContextOptions o;
  o.device = g.device;
  o.validation = g.validation;
  o.validation_features.synchronization = g.validation;
  o.profile = !g.profile.empty();
  o.shader_dir = g.shader_dir;
  // A node's watchdog can bound every fence wait (a stuck device then ends the command with an error
  // naming the submission instead of hanging it); unset, the engine's default bound applies.
  if (const char* ms = std::getenv("UNIPLANE_FENCE_TIMEOUT_MS"); ms && *ms) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(ms, &end, 10);
    if (*end || ms[0] == '-')
      throw Error(std::string("UNIPLANE_FENCE_TIMEOUT_MS='") + ms +
                  "': expected a whole number of milliseconds (0: wait forever)");
    o.fence_timeout_ms = v;
  }
  o.kernels = g.kernels == "cpu"   ? vk::KernelTarget::cpu
              : g.kernels == "gpu" ? vk::KernelTarget::gpu
                                   : vk::KernelTarget::automatic;
  if (!g.no_cache) {
    if (!g.cache_dir.empty()) {
      o.pipeline_cache_dir = g.cache_dir;
    } else if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
      o.pipeline_cache_dir = (std::filesystem::path(xdg) / "uniplane").string();
    } else if (const char* home = std::getenv("HOME"); home && *home) {
      o.pipeline_cache_dir = (std::filesystem::path(home) / ".cache" / "uniplane").string();
    }
  }
  return o;
}

void finish_profile(vk::Context& ctx, const GlobalOptions& g) {
  if (g.profile.empty() || !ctx.profiler()) return;
  ctx.profiler()->write_chrome_trace(g.profile);
  std::cout << "\nGPU time per op (" << ctx.caps().name << "):\n" << ctx.profiler()->format_table();
  std::cout << "profile: " << ctx.profiler()->events().size() << " dispatches written to " << g.profile
            << "\n";
}

void run_profiled_bench(const GlobalOptions& g, const std::function<void(vk::Context&)>& bench) {
  vk::ContextOptions co = context_options(g);
  co.profile = true;
  vk::Context ctx(co);
  bench(ctx);
  finish_profile(ctx, g);
}

void run_checked_bench(const GlobalOptions& g, const std::function<int(vk::Context&)>& bench,
                       const std::string& mismatch) {
  int rc = 0;
  run_profiled_bench(g, [&](vk::Context& ctx) { rc = bench(ctx); });
  if (rc != 0) throw Error(mismatch);
}

}  // namespace uniplane::cli
