// `uniplane bench decoder`: the plane decoder (host/decoder/plane_decoder.h) on one fragment of random ξ,
// Nv voxels that are all keys (Nk = Nv: the key cap is not applied, so the figures are per key count),
// positions uniform in a 3.84 m fragment box, no track queries: ms per fragment of the forward and of
// forward + backward (tape, MSE against zero targets on every prediction's class and mask logits: deep
// supervision reaches every parameter and ξ), device time from the profiler's timestamps; the FLOP count
// (PlaneDecoder::forward_flops; backward counted as 2x); and the attention dispatches alone: their ms and
// GFLOP/s (the flops the attention op declares: its QK^T and PV products and the softmax, cross- and
// self-attention together); and the device time's split by shader family (the five largest).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace uniplane::vk {
class Context;
}

namespace uniplane::bench {

struct DecoderBenchOptions {
  std::vector<std::string> presets{"small", "paper"};  // preset names or JSON config files
  std::vector<int64_t> voxels{16384, 65536};           // Nv = Nk per run
  int repeats = 1;                                     // timed repeats after one warm-up (median)
  bool no_backward = false;                            // forward only
};

// Prints one line per (preset, voxels, pass) to `out`. The context must have profiling on.
void run_decoder_bench(vk::Context& ctx, const DecoderBenchOptions& options, std::ostream& out);

}  // namespace uniplane::bench
