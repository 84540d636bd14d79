// `uniplane bench point-voxel`: SPVCNN's point branch (engine/ops/point_voxel.h) on the surface voxels of
// a fragment (the six walls of a box, stride 1) and their parents at stride `ratio`: the map, trilinear
// devoxelisation, mean voxelisation and both backwards, beside an OpenMP CPU peer (-O3 -march=native).
#pragma once

#include <array>
#include <ostream>

namespace uniplane::vk {
class Context;
}

namespace uniplane::bench {

struct PointVoxelBenchOptions {
  std::array<int, 3> fragment{96, 96, 96};  // fragment size in finest voxels: ~55k wall voxels
  int ratio = 4;                            // coarse stride / point stride (SPVCNN: two stride-2 stages)
  int channels = 32;
  int repeats = 5;
  int peer_threads = 2;
};

// Prints the figures to `out`; returns non-zero if a shader result disagrees with the peer. The context
// must have profiling on (kernel timestamps).
int run_point_voxel_bench(vk::Context& ctx, const PointVoxelBenchOptions& options, std::ostream& out);

}  // namespace uniplane::bench
