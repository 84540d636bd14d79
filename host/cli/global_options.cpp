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
  app.add_option(
         "--fence-timeout-ms", g.fence_timeout_ms,
         "Bound of every wait for the device, in ms (0: none; default: the engine's 10 minutes): a stuck "
         "device then ends the command with an error naming the submission instead of hanging it")
      ->check(CLI::NonNegativeNumber);
}

}  // namespace uniplane::cli
