#include "host/util/run_options.h"

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "engine/vk/profiler.h"
#include "host/shaders/host_shaders.h"

namespace uniplane::host {

vk::ContextOptions context_options(const RunOptions& g) {
  vk::ContextOptions o;
  o.device = g.device;
  o.validation = g.validation;
  o.validation_features.synchronization = g.validation;
  if (g.fence_timeout_ms >= 0) o.fence_timeout_ms = uint64_t(g.fence_timeout_ms);
  o.profile = !g.profile.empty();
  o.shader_dir = g.shader_dir;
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
  return with_host_shaders(o);
}

void finish_profile(vk::Context& ctx, const RunOptions& g) {
  if (g.profile.empty() || !ctx.profiler()) return;
  ctx.profiler()->write_chrome_trace(g.profile);
  std::cout << "\nGPU time per op (" << ctx.caps().name << "):\n" << ctx.profiler()->format_table();
  std::cout << "profile: " << ctx.profiler()->events().size() << " dispatches written to " << g.profile
            << "\n";
}

}  // namespace uniplane::host
