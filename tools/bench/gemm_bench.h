// `uniplane bench gemm`: the shader GEMM (ops::gemm) against Eigen's float GEMM on the same machine.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

#include "engine/ops/gemm.h"

namespace uniplane::vk {
class Context;
}

namespace uniplane::bench {

struct GemmBenchOptions {
  int64_t m = 1024, n = 1024, k = 1024;
  int repeats = 5;
  bool trans_a = false, trans_b = false;
  int peer_threads = 2;  // OpenMP threads of the Eigen peer
  ops::GemmPath path = ops::GemmPath::automatic;
  ops::GemmTile tile;  // the rotation kernel's tile; automatic unless forced (--tile)
};

// Parses "ROWSxCOLSxKU" (rows and columns of C per subgroup, multiples of 8; the k unroll, a multiple
// of 4), e.g. "32x32x8", into a rotation tile; throws Error naming the rule broken.
ops::GemmTile parse_gemm_tile(const std::string& text);

// Prints the figures to `out`. The context must have profiling on (kernel-only timestamps).
// Returns 0, or 1 when the result disagrees with Eigen.
int run_gemm_bench(vk::Context& ctx, const GemmBenchOptions& options, std::ostream& out);

}  // namespace uniplane::bench
