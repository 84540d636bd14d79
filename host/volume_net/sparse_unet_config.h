// Settings of the per-level 3D network (host/volume_net/sparse_unet.h), one JSON object; every field
// optional (the defaults below are PlanarRecon's network with UniPlane's inputs):
//   "widths":         the five base channel widths [c0, c1, c2, c3, c4] of the SPVCNN U-Net (stem,
//                     stage1, stage2, up1, up2). Default [32, 64, 128, 96, 96] (PlanarRecon
//                     models/modules.py).
//   "ratios":         per level, coarsest first, the width multiplier cr (PlanarRecon: 1, 1/2, 1/4 for the
//                     16 / 8 / 4 cm levels); a level's widths are round(widths · cr). The number of entries
//                     is the number of levels. Default [1, 0.5, 0.25].
//   "input_channels": per level, the channels of the level input (engine/ops/level_input.h: [parent
//                     features | mean | std | count | depth]). Default [162, 178, 98]: the `small` /
//                     `paper` backbone's 80 / 40 / 24 channels at 1/16, 1/8, 1/4 give 2·80 + 2 at level 0
//                     and c4(previous level) + 2·C + 2 after it (96 + 82, 48 + 50); 6 more per level with
//                     the pipeline's photo-consistency input (host/pipeline/photo_consistency.h). A
//                     pipeline config that leaves it out gets the channels its backbone implies.
//   "norm_groups":    groups of the group norm after every convolution and point transform; must divide
//                     every level width. Default 8. Group norm rather than PlanarRecon's batch norm: a
//                     training batch is one fragment, so batch statistics would be one fragment's and would
//                     differ between training and inference (running averages); group norm computes the
//                     same thing in both (engine/ops/group_norm.h).
//   "norm_eps":       the norms' epsilon. Default 1e-5.
//   "point_branch":   SPVCNN's point branch (the two point transforms, trilinear devoxelize / voxelize_mean
//                     through the coarsest stage, engine/ops/point_voxel.h). Default true (PlanarRecon).
//   "embedding_channels": C_ξ, the channels of the per-voxel embedding ξ at the finest level that the
//                     plane decoder uses (UniPlane §3 "Transformers-based Plane Detection": "per voxel
//                     embedding ξ_voxel ∈ C_ξ × D³"; the paper gives no value). Default 32.
//   "head_hidden":    hidden width of the finest level's plane-parameter MLPs (normal 3, offset 1, centre
//                     offset 3); 0 means the finest level's c4 (PlanarRecon's centre MLP is 24 → 24 → 3).
//                     Default 0.
// Presets: "paper" = the defaults; "tiny" = widths [8, 8, 16, 8, 8] at ratios [1, 1, 1], 2 groups, inputs
// [6, 14, 14], C_ξ 4 (tests and quick runs).
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace uniplane::volume_net {

struct SparseUNetConfig {
  std::array<int64_t, 5> widths{32, 64, 128, 96, 96};
  std::vector<double> ratios{1.0, 0.5, 0.25};
  std::vector<int64_t> input_channels{162, 178, 98};
  int norm_groups = 8;
  double norm_eps = 1e-5;
  bool point_branch = true;
  int64_t embedding_channels = 32;
  int64_t head_hidden = 0;

  static SparseUNetConfig paper() { return {}; }
  static SparseUNetConfig tiny();
  // "paper" or "tiny"; throws naming the choices otherwise.
  static SparseUNetConfig preset(const std::string& name);

  // Throws Error naming `source` and the field for unknown fields, wrong types or values out of range.
  static SparseUNetConfig from_json(const nlohmann::json& j, const std::string& source);
  nlohmann::json to_json() const;
  void validate(const std::string& source) const;

  size_t levels() const { return ratios.size(); }
  // round(widths · ratios[level]).
  std::array<int64_t, 5> level_widths(size_t level) const;
  int64_t finest_head_hidden() const;  // head_hidden, or the finest level's c4
};

// A preset name, or the path of a JSON file holding the config.
SparseUNetConfig load_sparse_unet_config(const std::string& name_or_path);

}  // namespace uniplane::volume_net
