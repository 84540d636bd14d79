// The bench subcommands (one file each in tools/bench/commands/, registered by add_bench_command in
// cmd_bench.cpp) and how they run a benchmark.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

#include "host/util/run_options.h"

namespace uniplane::bench {

using host::context_options;
using host::finish_profile;
using host::RunOptions;

// Runs a benchmark on a context with profiling on (its device times come from per-dispatch timestamps),
// then finish_profile.
void run_profiled_bench(const RunOptions& g, const std::function<void(vk::Context&)>& bench);
// The same for a benchmark that checks its results: a non-zero return of `bench` (a result that disagrees
// with its peer) throws Error with `mismatch`, after the profile is written.
void run_checked_bench(const RunOptions& g, const std::function<int(vk::Context&)>& bench,
                       const std::string& mismatch);

void add_bench_train_mlp(CLI::App& bench, RunOptions& g);      // cmd_bench_train_mlp.cpp
void add_bench_backbone(CLI::App& bench, RunOptions& g);       // cmd_bench_backbone.cpp
void add_bench_backproject(CLI::App& bench, RunOptions& g);    // cmd_bench_backproject.cpp
void add_bench_kernel_map(CLI::App& bench, RunOptions& g);     // cmd_bench_kernel_map.cpp
void add_bench_alloc(CLI::App& bench, RunOptions& g);          // cmd_bench_alloc.cpp
void add_bench_sparse(CLI::App& bench, RunOptions& g);         // cmd_bench_sparse.cpp
void add_bench_fragment(CLI::App& bench, RunOptions& g);       // cmd_bench_fragment.cpp
void add_bench_decoder(CLI::App& bench, RunOptions& g);        // cmd_bench_decoder.cpp
void add_bench_raster(CLI::App& bench, RunOptions& g);         // cmd_bench_raster.cpp
void add_bench_train_step(CLI::App& bench, RunOptions& g);     // cmd_bench_train_step.cpp
void add_bench_multiview_cue(CLI::App& bench, RunOptions& g);  // cmd_bench_multiview_cue.cpp

}  // namespace uniplane::bench
