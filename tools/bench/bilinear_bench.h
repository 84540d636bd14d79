// `uniplane bench bilinear`: ops::bilinear_sample (engine/ops/bilinear_sample.h) forward and backward (to
// the maps and the points) on a fragment's feature maps (by default 9 views of 120x160x24, PlanarRecon's
// 1/4 level of 640x480) sampled at 200k random points in all over the maps' frustum, beside an OpenMP CPU
// peer (-O3 -march=native).
#pragma once

#include <ostream>

namespace uniplane::vk {
class Context;
}

namespace uniplane::bench {

struct BilinearBenchOptions {
  int maps = 9, height = 120, width = 160, channels = 24;
  int points = 200000;  // in all, split evenly over the maps
  int repeats = 5;
  int peer_threads = 2;
};

// Prints the figures to `out`; returns non-zero if a shader result disagrees with the peer. The context
// must have profiling on (kernel timestamps).
int run_bilinear_bench(vk::Context& ctx, const BilinearBenchOptions& options, std::ostream& out);

}  // namespace uniplane::bench
