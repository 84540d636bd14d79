// The CPU peer of bilinear sampling's bench row (tests/ops/bilinear_sample.cpp, run by tests/op_bench):
// bilinear sampling (engine/ops/bilinear_sample.h, zeros padding) and its backward as plain float loops built
// for this CPU (bilinear_peer.cpp gets -O3 -march=native), parallelised with OpenMP. The image gradient
// scatters into one private image per thread, then sums those in thread order, so it is deterministic for a
// fixed thread count.
#pragma once

#include <cstdint>
#include <vector>

namespace uniplane::bench {

struct PeerBilinearProblem {
  int64_t n = 0, h = 0, w = 0, c = 0, p = 0;
  const std::vector<float>* image = nullptr;     // (n, h, w, c)
  const std::vector<float>* points = nullptr;    // (n, p, 2)
  const std::vector<float>* grad_out = nullptr;  // (n, p, c)
};

struct PeerBilinearResult {
  std::vector<double> forward_seconds, backward_seconds;  // per timed repeat
  std::vector<float> out, grad_image, grad_points;        // from the last repeat
  int threads = 0;
};

PeerBilinearResult cpu_bilinear(const PeerBilinearProblem& p, int repeats, int threads);

}  // namespace uniplane::bench
