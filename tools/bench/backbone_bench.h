// `uniplane bench backbone --config small|paper`: the MNASNet + FPN backbone (host/backbone) at the
// config's input size, forward and forward + backward (tape, MSE against zero targets on the three
// outputs, every parameter's gradient), ms per image and GFLOP/s from the per-layer FLOP count, a
// per-layer-type split (dense 3x3, 1x1, depthwise 3x3 / 5x5: each conv timed alone on its own shapes from
// the profiler's timestamps), beside ops::gemm at 1024^3 and PyTorch's CPU build of the same network in the
// same run.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

namespace uniplane::vk {
class Context;
}

namespace uniplane::bench {

struct BackboneBenchOptions {
  std::string config = "small";  // preset name, or a JSON config file path
  int64_t batch = 1;             // images per forward (a fragment is 9)
  int repeats = 3;
  bool no_split = false;  // skip the per-layer timing
  // The PyTorch CPU peer (tools/bench/backbone_torch_peer.py) on the same size and batch; skipped with a
  // line when python3-torch is not installed. Threads: 0 = as many as lavapipe uses (LP_NUM_THREADS, else
  // the CPU count).
  bool torch_peer = true;
  std::string torch_peer_script;  // "" = the one beside this bench's sources
  int peer_threads = 0;
};

// Prints the figures to `out`. The context must have profiling on.
void run_backbone_bench(vk::Context& ctx, const BackboneBenchOptions& options, std::ostream& out);

}  // namespace uniplane::bench
