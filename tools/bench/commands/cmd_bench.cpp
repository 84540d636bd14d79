// `uniplane bench ...`: benchmarks with printed figures (speed goals live here, never in tests).
#include <iostream>
#include <memory>

#include "engine/util/error.h"
#include "tools/bench/bench_commands.h"
#include "tools/bench/commands/bench_subcommands.h"
#include "tools/bench/gemm_bench.h"

namespace uniplane::bench {

void run_profiled_bench(const RunOptions& g, const std::function<void(vk::Context&)>& bench) {
  vk::ContextOptions co = context_options(g);
  co.profile = true;
  vk::Context ctx(co);
  bench(ctx);
  finish_profile(ctx, g);
}

void run_checked_bench(const RunOptions& g, const std::function<int(vk::Context&)>& bench,
                       const std::string& mismatch) {
  int rc = 0;
  run_profiled_bench(g, [&](vk::Context& ctx) { rc = bench(ctx); });
  if (rc != 0) throw Error(mismatch);
}

namespace {

void add_bench_gemm(CLI::App& bench, RunOptions& g) {
  auto o = std::make_shared<bench::GemmBenchOptions>();
  auto* cmd = bench.add_subcommand(
      "gemm", "Shader GEMM (packing included) vs Eigen float GEMM (-O3 -march=native, OpenMP)");
  cmd->add_option("--m", o->m, "Rows of C")->capture_default_str();
  cmd->add_option("--n", o->n, "Columns of C")->capture_default_str();
  cmd->add_option("--k", o->k, "Inner dimension")->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "Timed repeats (median reported)")->capture_default_str();
  cmd->add_flag("--trans-a", o->trans_a, "A is stored K x M");
  cmd->add_flag("--trans-b", o->trans_b, "B is stored N x K");
  cmd->add_option("--path", o->path, "CPU formulation: auto, packed (pack + rotate) or direct")
      ->transform(
          CLI::CheckedTransformer(std::map<std::string, ops::GemmPath>{{"auto", ops::GemmPath::automatic},
                                                                       {"packed", ops::GemmPath::packed},
                                                                       {"direct", ops::GemmPath::direct}}));
  cmd->add_option("--peer-threads", o->peer_threads, "OpenMP threads of the Eigen peer")
      ->capture_default_str();
  auto tile = std::make_shared<std::string>();
  cmd->add_option("--tile", *tile,
                  "Force the CPU rotation kernel's tile: ROWSxCOLSxKU per subgroup, e.g. 32x32x8 "
                  "(default: chosen per shape)");
  cmd->callback([o, tile, &g] {
    if (!tile->empty()) o->tile = bench::parse_gemm_tile(*tile);
    run_checked_bench(
        g, [&](vk::Context& ctx) { return bench::run_gemm_bench(ctx, *o, std::cout); },
        "bench gemm: the shader result disagrees with Eigen");
  });
}

}  // namespace

void add_bench_command(CLI::App& app, RunOptions& g) {
  auto* bench = app.add_subcommand("bench", "Benchmarks: median figures beside the best CPU peer");
  bench->require_subcommand(1);
  add_bench_gemm(*bench, g);
  add_bench_train_mlp(*bench, g);
  add_bench_backproject(*bench, g);
  add_bench_kernel_map(*bench, g);
  add_bench_alloc(*bench, g);
  add_bench_sparse(*bench, g);
  add_bench_backbone(*bench, g);
  add_bench_fragment(*bench, g);
  add_bench_decoder(*bench, g);
  add_bench_raster(*bench, g);
  add_bench_train_step(*bench, g);
  add_bench_multiview_cue(*bench, g);
}

}  // namespace uniplane::bench
