// Double-precision reference of the per-level sparse U-Net (host/volume_net/sparse_unet.h), assembled
// from the op references (sparse_conv, group_norm, linear, point_voxel): the same layer sequence, parameters
// by their dotted names, kernel maps given as plain arrays (the GPU maps downloaded; engine/ops/kernel_map is
// checked against the CPU maps by its own tests).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "tests/reference/point_voxel.h"

namespace uniplane::ref {

struct PlainKernelMap {
  int kernel_volume = 0;
  int64_t n_in = 0, n_out = 0;
  std::vector<int32_t> nbr;  // (K, n_out)
};

struct SparseUNetMapsRef {
  int64_t n[3] = {0, 0, 0};  // voxels at strides s, 2s, 4s
  PlainKernelMap subm[3], down[2], up[2];
  RefPointVoxelMap points;  // s0 ↔ s2 (tests/reference/point_voxel), for the point branch
};

struct SparseUNetShapeRef {
  int64_t in_channels = 0;
  std::array<int64_t, 5> c{};
  int groups = 1;
  double eps = 1e-5;
  bool point_branch = false;
};

using ParamValues = std::map<std::string, std::vector<double>>;

// (n[0], c4) from x (n[0], in_channels); parameters under `prefix` (e.g. "sp_convs.0.").
std::vector<double> sparse_unet(const SparseUNetShapeRef& shape, const ParamValues& params,
                                const std::string& prefix, const SparseUNetMapsRef& maps,
                                const std::vector<double>& x);

}  // namespace uniplane::ref
