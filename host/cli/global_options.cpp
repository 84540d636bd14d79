#include "host/cli/commands.h"

namespace uniplane::cli {

void add_global_options(CLI::App& app, GlobalOptions& g) {
  app.fallthrough();  // global options may also follow the subcommand
  app.add_option("--device", g.device,
                 "Vulkan device: index or name substring (default: discrete > integrated > CPU)");
  app.add_flag("--validation", g.validation, "Enable the Khronos validation layer");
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

}  // namespace uniplane::cli
