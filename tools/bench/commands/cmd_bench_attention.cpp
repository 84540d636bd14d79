// `uniplane bench attention` (registered by cmd_bench.cpp): fused vs unfused masked multi-head attention.
#include <iostream>
#include <memory>

#include "engine/util/error.h"
#include "tools/bench/attention_bench.h"
#include "tools/bench/commands/bench_subcommands.h"

namespace uniplane::bench {

void add_bench_attention(CLI::App& bench, RunOptions& g) {
  auto o = std::make_shared<bench::AttentionBenchOptions>();
  auto* cmd = bench.add_subcommand("attention",
                                   "Masked multi-head attention (ops::attention_forward / backward), fused "
                                   "flash-style kernel vs the unfused GEMM + softmax path");
  cmd->add_option("--shapes", o->shapes, "Shapes as C:HEADS:NQ (the decoder's small and paper models)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--keys", o->keys, "Key counts Nk")->delimiter(',')->capture_default_str();
  cmd->add_option("--mask-density", o->mask_density, "Fraction of mask bits set")->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "Timed repeats (median reported)")->capture_default_str();
  cmd->add_flag("!--no-unfused", o->unfused, "Time only the fused path");
  cmd->callback([o, &g] {
    run_checked_bench(
        g, [&](vk::Context& ctx) { return bench::run_attention_bench(ctx, *o, std::cout); },
        "bench attention: the fused and unfused results disagree");
  });
}

}  // namespace uniplane::bench
