// `uniplane bench alloc` (registered by cmd_bench.cpp): a large per-step temporary, allocated, written
// and freed in a loop, with the dedicated-block cache on (default) or off (--no-block-cache).
#include <iostream>
#include <memory>

#include "tools/bench/alloc_bench.h"
#include "tools/bench/commands/bench_subcommands.h"

namespace uniplane::bench {

void add_bench_alloc(CLI::App& bench, RunOptions& g) {
  auto o = std::make_shared<bench::AllocBenchOptions>();
  auto no_cache = std::make_shared<bool>(false);
  auto* cmd =
      bench.add_subcommand("alloc", "Allocate, fill and free a large tensor in a loop (ms per iteration)");
  cmd->add_option("--mb", o->megabytes, "Tensor size in MB (over 32 MB: a dedicated block)")
      ->capture_default_str();
  cmd->add_option("--iterations", o->iterations, "Iterations (median reported)")->capture_default_str();
  cmd->add_flag("--no-block-cache", *no_cache, "Free released dedicated blocks at once (the old behaviour)");
  cmd->callback([o, no_cache, &g] {
    vk::ContextOptions co = context_options(g);
    if (*no_cache) co.memory.dedicated_cache_bytes = 0;
    vk::Context ctx(co);
    bench::run_alloc_bench(ctx, *o, std::cout);
    finish_profile(ctx, g);
  });
}

}  // namespace uniplane::bench
