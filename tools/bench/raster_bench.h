// `uniplane bench raster`: ops::plane_raster (engine/ops/plane_raster.h) forward and backward (to every
// plane parameter) on a fragment's views (by default 9) of random planes filling the frustum, for each
// plane count x image size asked (by default 50 and 150 planes at 320x240 and 640x480), beside an OpenMP
// CPU peer of the forward (-O3 -march=native).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace uniplane::vk {
class Context;
}

namespace uniplane::bench {

struct RasterBenchOptions {
  int views = 9;
  std::vector<int> planes{50, 150};
  std::vector<std::string> sizes{"320x240", "640x480"};  // WxH
  int bins = 32;
  float tau = 0.02f;
  int repeats = 3;
  int peer_threads = 2;
  bool backward = true;
};

// Prints the figures to `out`; returns non-zero if the shader forward disagrees with the peer. The context
// must have profiling on (kernel timestamps).
int run_raster_bench(vk::Context& ctx, const RasterBenchOptions& options, std::ostream& out);

}  // namespace uniplane::bench
