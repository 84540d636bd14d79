// The options every `uniplane` command and bench shares (the CLI's global options, host/cli): which
// device, validation, profile output, pipeline cache and shader formulations. Plain data, so the CLI
// (host/cli) and the bench commands (tools/bench) fill and read the same struct without depending on
// each other.
#pragma once

#include <cstdint>
#include <string>

#include "engine/vk/context.h"

namespace uniplane::host {

struct RunOptions {
  std::string device;             // --device: index or name substring
  bool validation = false;        // --validation
  std::string profile;            // --profile FILE.json
  std::string cache_dir;          // --cache-dir (pipeline cache); default ~/.cache/uniplane
  bool no_cache = false;          // --no-cache
  std::string kernels = "auto";   // --kernels auto|cpu|gpu
  std::string shader_dir;         // --shader-dir: edited GLSL in place of the embedded SPIR-V
  int64_t fence_timeout_ms = -1;  // --fence-timeout-ms (0: no bound; -1: the engine's default)
};

// The engine context options they select (validation with its synchronisation checks; the pipeline cache
// under $XDG_CACHE_HOME or ~/.cache unless
// --cache-dir or --no-cache), with the host's shaders (host/shaders/host_shaders.h).
vk::ContextOptions context_options(const RunOptions& o);
// Writes --profile output (Chrome trace) and prints the per-shader table, if profiling was requested.
void finish_profile(vk::Context& ctx, const RunOptions& o);

}  // namespace uniplane::host
