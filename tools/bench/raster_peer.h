// The CPU peer of `uniplane bench raster`: the plane rasterizer's forward (engine/ops/plane_raster.h) as a
// plain float loop over pixels built for this CPU (raster_peer.cpp gets -O3 -march=native), parallelised
// with OpenMP: the same rays, hit rule, cull by reach, coverage floor, insertion sort by depth and
// front-to-back compositing.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace uniplane::bench {

struct PeerRasterProblem {
  int64_t views = 0, height = 0, width = 0, planes = 0, bins = 0;
  const std::vector<float>* intrinsics = nullptr;  // (V, 4)
  const std::vector<float>* poses = nullptr;       // (V, 4, 4)
  const std::vector<float>* normals = nullptr;     // (P, 3)
  const std::vector<float>* offsets = nullptr;     // (P)
  const std::vector<float>* centres = nullptr;     // (P, 3)
  const std::vector<float>* axes = nullptr;        // (P, 3)
  const std::vector<float>* radii = nullptr;       // (P, K)
  const std::vector<float>* colours = nullptr;     // (P, 3)
  float tau = 0.02f, near = 1e-3f, parallel_eps = 1e-4f;
  std::array<float, 3> background{0, 0, 0};
};

struct PeerRasterResult {
  std::vector<double> forward_seconds;  // per timed repeat
  std::vector<float> colour;            // (V, H, W, 3), from the last repeat
  int threads = 0;
};

PeerRasterResult cpu_raster(const PeerRasterProblem& p, int repeats, int threads);

}  // namespace uniplane::bench
