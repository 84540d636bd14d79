// `uniplane bench sparse` (registered by cmd_bench.cpp): one submanifold 3x3x3 sparse convolution.
#include <iostream>
#include <memory>

#include "engine/util/error.h"
#include "tools/bench/commands/bench_subcommands.h"
#include "tools/bench/sparse_conv_bench.h"

namespace uniplane::bench {

void add_bench_sparse(CLI::App& bench, RunOptions& g) {
  auto o = std::make_shared<bench::SparseBenchOptions>();
  auto* cmd =
      bench.add_subcommand("sparse",
                           "Submanifold 3x3x3 sparse conv on a voxelised box room: forward, input and "
                           "weight gradient vs Eigen gather-GEMM-scatter");
  cmd->add_option("--voxel-cm", o->voxel_cm, "Voxel size in cm")->capture_default_str();
  cmd->add_option("--cin", o->cin, "Input channels")->capture_default_str();
  cmd->add_option("--cout", o->cout, "Output channels")->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "Timed repeats (median reported)")->capture_default_str();
  cmd->add_option("--peer-threads", o->peer_threads, "OpenMP threads of the Eigen peer")
      ->capture_default_str();
  cmd->callback([o, &g] {
    run_checked_bench(
        g, [&](vk::Context& ctx) { return bench::run_sparse_bench(ctx, *o, std::cout); },
        "bench sparse: a shader result disagrees with Eigen");
  });
}

}  // namespace uniplane::bench
