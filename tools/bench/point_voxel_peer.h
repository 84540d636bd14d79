// The CPU peer of the point-voxel bench rows (tests/ops/point_voxel.cpp, run by tests/op_bench): SPVCNN's
// point branch (engine/ops/point_voxel.h) as plain float loops built for this CPU (point_voxel_peer.cpp gets
// -O3 -march=native), parallelised with OpenMP. Both backwards gather through transposed lists built once,
// untimed (part of the map, as the engine's index grid is), so every pass is deterministic and needs no
// atomics.
#pragma once

#include <cstdint>
#include <vector>

namespace uniplane::bench {

struct PeerPointVoxelProblem {
  int64_t n_points = 0, n_voxels = 0, channels = 0;
  const std::vector<int32_t>* corner_rows = nullptr;   // (8, n_points), -1 missing
  const std::vector<float>* corner_weights = nullptr;  // (8, n_points)
  const std::vector<int32_t>* cell_rows = nullptr;     // (n_points), -1 dropped
  const std::vector<float>* voxel = nullptr;           // (n_voxels, C): devoxelize input
  const std::vector<float>* points = nullptr;          // (n_points, C): voxelize input, devoxelize grad
  const std::vector<float>* grad_voxels = nullptr;     // (n_voxels, C): voxelize_mean's upstream gradient
};

struct PeerPointVoxelResult {
  // Seconds per timed repeat of: devoxelize, devoxelize backward, voxelize mean, its backward.
  std::vector<double> seconds[4];
  std::vector<float> out[4];  // from the last repeat
  int threads = 0;
};

PeerPointVoxelResult cpu_point_voxel(const PeerPointVoxelProblem& p, int repeats, int threads);

}  // namespace uniplane::bench
