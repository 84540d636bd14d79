// `uniplane bench attention`: ops::attention_forward / attention_backward (engine/ops/attention.h), the
// fused and the unfused path, on the plane decoder's masked cross-attention shapes (by default the small
// model, C 64 / 4 heads / 32 queries, and the paper's, C 256 / 8 heads / 100 queries, at 16k and 64k keys)
// under a random mask with about 30% of the bits set. The unfused path is the peer: the outputs and
// gradients of the two are compared.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace uniplane::vk {
class Context;
}

namespace uniplane::bench {

struct AttentionBenchShape {
  int64_t channels = 64, heads = 4, queries = 32;
};
// "C:HEADS:NQ", e.g. "256:8:100"; throws on anything else.
AttentionBenchShape parse_attention_shape(const std::string& text);

struct AttentionBenchOptions {
  std::vector<std::string> shapes = {"64:4:32", "256:8:100"};  // C:heads:Nq
  std::vector<int64_t> keys = {16384, 65536};
  double mask_density = 0.3;  // fraction of mask bits set
  int repeats = 3;
  bool unfused = true;  // also time the unfused path (and compare against it)
};

// Prints the table to `out`; returns non-zero if the fused and unfused results disagree. The context must
// have profiling on (kernel timestamps).
int run_attention_bench(vk::Context& ctx, const AttentionBenchOptions& options, std::ostream& out);

}  // namespace uniplane::bench
