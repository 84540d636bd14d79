// The per-level 3D network of the fragment volume (issue 6, point 4): PlanarRecon's SPVCNN-style sparse
// U-Net (models/modules.py SPVCNN, research/planarrecon.md §3) per level, with the heads (§4), assembled
// from engine ops like the 2D backbone (host/backbone). Widths c = round([32, 64, 128, 96, 96] · cr) with
// cr = 1, 1/2, 1/4 for the 16 / 8 / 4 cm levels (sparse_unet_config.h). On a level's voxel set at stride s:
//
//   x0 = stem      : 3³ subm conv (Cin → c0) + norm + ReLU                                  stride s
//   x1 = stage1    : 2³ stride-2 conv (c0 → c0) + norm + ReLU, ResBlock(c0 → c1), ResBlock(c1)  2s
//   x2 = stage2    : 2³ stride-2 conv (c1 → c1) + norm + ReLU, ResBlock(c1 → c2), ResBlock(c2)  4s
//   y3 = up1       : 2³ transposed conv (c2 → c3) + norm + ReLU, [y3 | x1],
//                    ResBlock(c3 + c1 → c3), ResBlock(c3)                                    2s
//   y4 = up2       : 2³ transposed conv (c3 → c4) + norm + ReLU, [y4 | x0],
//                    ResBlock(c4 + c0 → c4), ResBlock(c4)                                    s
//   out = y4 (N, c4)
// With the point branch (SPVCNN; config point_branch, the default) the level's voxels are also the
// points (so SPVCNN's voxel_to_point / point_to_voxel at the level's own stride are the identity):
//   z1 = devoxelize(x2 → points) + PointTransform(c0 → c2)(x0)      (engine/ops/point_voxel.h, trilinear)
//   up1 then starts from voxelize_mean(z1 → x2's set) instead of x2
//   out = y4 + PointTransform(c2 → c4)(z1)
// A ResBlock is relu(norm(conv3(relu(norm(conv3(x))))) + shortcut), the shortcut a 1x1 conv + norm when
// the channels change (sparse_blocks.h). Kernel maps come from an ops::KernelMapCache (dense index-grid
// lookups for fragments), each built once per forward. (SPVCNN's dropout before up1 is left out.)
//
// Heads (SparseVoxelNet): occupancy logit Linear(c4 → 1) per level ("occ_preds.<l>"); at the finest level
// the per-voxel plane parameters, each a small MLP c4 → h → k with ReLU (PlanarRecon's heads are Linear,
// BN, ReLU, Linear; the norm is left out here: per-voxel rows of one fragment): "normal_pred" (k = 3, the
// normal, unnormalised), "offset_pred" (k = 1, the plane offset), "center_pred" (k = 3, the offset from
// the voxel to its plane's centre); and the voxel embedding ξ = Linear(c4 → C_ξ) ("embedding_pred", UniPlane
// §3 "per voxel embedding ξ ∈ C_ξ"). MLP layers are "fc0", "fc1" (nn::Mlp).
//
// Parameter names (safetensors through nn::save_checkpoint / load_checkpoint) follow PlanarRecon's
// FragNet where it has them: "sp_convs.<l>.stem.0.kernel", "sp_convs.<l>.stem.1.{weight,bias}",
// "sp_convs.<l>.stage1.0.net.0.kernel", "sp_convs.<l>.stage1.1.net.{0,3}.kernel",
// "sp_convs.<l>.stage1.1.downsample.0.kernel", "sp_convs.<l>.up1.0.net.0.kernel",
// "sp_convs.<l>.up1.1.{0,1}.net...", "sp_convs.<l>.point_transforms.{0,1}.{0.weight,0.bias,1.weight,1.bias}".
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "engine/nn/layers.h"
#include "engine/nn/module.h"
#include "engine/ops/kernel_map.h"
#include "engine/ops/point_voxel.h"
#include "host/volume_net/coarse_to_fine.h"
#include "host/volume_net/sparse_blocks.h"
#include "host/volume_net/sparse_unet_config.h"

namespace uniplane::volume_net {

// Every voxel set and kernel map one U-Net forward uses; the maps live in the cache that built them.
struct UNetMaps {
  ops::SparseVoxels s0, s1, s2;  // strides s, 2s, 4s
  const ops::KernelMap* subm[3] = {};
  const ops::KernelMap* identity[3] = {};
  const ops::KernelMap* down[2] = {};        // s0 → s1, s1 → s2
  const ops::KernelMap* up[2] = {};          // s1 → s0, s2 → s1
  std::optional<ops::PointVoxelMap> points;  // s0 (the points) ↔ s2, for the point branch
};
// Records the map builds into rec (the strided ones submit and wait once: sort_unique); `set` must be
// sorted (ops::sort_unique) and its coordinates ready. With point_grid (the fragment grid) the point
// branch's map is built too.
UNetMaps build_unet_maps(vk::Recorder& rec, ops::KernelMapCache& cache, const ops::SparseVoxels& set,
                         const ops::FragmentGrid* point_grid = nullptr);

class SparseUNet : public nn::Module {
 public:
  SparseUNet(int64_t in_channels, const std::array<int64_t, 5>& widths, const NormOptions& norm,
             bool point_branch);
  // (maps.s0.size(), c4) from x (maps.s0.size(), in_channels), rows in the order of maps.s0. With the
  // point branch, maps.points must be set.
  Tensor forward(vk::Recorder& rec, nn::Tape* tape, const UNetMaps& maps, const Tensor& x) const;

  int64_t in_channels() const { return in_channels_; }
  int64_t out_channels() const { return widths_[4]; }
  bool point_branch() const { return point_branch_; }
  const std::array<int64_t, 5>& widths() const { return widths_; }
  // Every convolution of one forward in order, with the map it runs on (for FLOP counts and peers).
  struct ConvUse {
    const SparseConv* conv;
    const ops::KernelMap* map;
  };
  std::vector<ConvUse> convs(const UNetMaps& maps) const;
  // Multiply-adds x 2 of the convolutions of one forward on these maps, counting only the gathered
  // pairs of each map (downloads the maps, so they must be ready), plus the point transforms. Norms,
  // ReLUs and the point-voxel interpolations are not counted.
  double forward_flops(const UNetMaps& maps) const;

 private:
  int64_t in_channels_;
  std::array<int64_t, 5> widths_;
  bool point_branch_;
  ConvBlock* stem_;
  ConvBlock *down1_, *down2_, *up1_, *up2_;
  ResidualBlock *res1a_, *res1b_, *res2a_, *res2b_, *res3a_, *res3b_, *res4a_, *res4b_;
  PointTransform *point0_ = nullptr, *point1_ = nullptr;
};

struct LevelHeads {
  Tensor occupancy;  // (N) logits
  // Finest level only (undefined elsewhere):
  Tensor normal;     // (N, 3)
  Tensor offset;     // (N, 1)
  Tensor center;     // (N, 3)
  Tensor embedding;  // (N, C_ξ)
};

struct LevelResult {
  Tensor features;  // (N, c4): the U-Net output, inherited by the children of kept voxels
  LevelHeads heads;
};

class SparseVoxelNet : public nn::Module {
 public:
  explicit SparseVoxelNet(const SparseUNetConfig& config);

  const SparseUNetConfig& config() const { return config_; }
  size_t levels() const { return unets_.size(); }
  const SparseUNet& unet(size_t level) const { return *unets_.at(level); }
  bool finest(size_t level) const { return level + 1 == levels(); }

  // The heads on a level's U-Net output.
  LevelHeads heads(vk::Recorder& rec, nn::Tape* tape, size_t level, const Tensor& features) const;
  // The maps the net needs on a sorted set (with the point map when the config has the point branch).
  UNetMaps build_maps(vk::Recorder& rec, ops::KernelMapCache& cache, const ops::FragmentGrid& grid,
                      const ops::SparseVoxels& set) const;
  // U-Net and heads on a sorted set inside `grid` (its maps from `cache`).
  LevelResult forward(vk::Recorder& rec, nn::Tape* tape, ops::KernelMapCache& cache,
                      const ops::FragmentGrid& grid, size_t level, const ops::SparseVoxels& set,
                      const Tensor& input) const;
  double heads_flops(size_t level, int64_t rows) const;

 private:
  SparseUNetConfig config_;
  std::vector<const SparseUNet*> unets_;
  std::vector<const nn::Linear*> occupancy_;
  const nn::Mlp *normal_, *offset_, *center_;
  const nn::Linear* embedding_;
};

// Per level timings and sizes the LevelNetwork can report (wall-clock ms of its own submissions).
struct LevelNetworkStage {
  int64_t voxels = 0;
  // maps_ms: the sort of the level's voxels and every kernel / point map; unet_ms: the gather into sorted
  // order and the U-Net; heads_ms: the heads.
  double maps_ms = 0, unet_ms = 0, heads_ms = 0;
  double unet_flops = 0, heads_flops = 0;  // filled when LevelNetworkOptions::count_flops
};

struct LevelNetworkOptions {
  // Submit and wait after the kernel maps, the U-Net and the heads, timing each (else everything is
  // recorded into the coarse-to-fine pass's recorder).
  bool separate_submissions = false;
  bool count_flops = false;                          // downloads the maps (needs separate_submissions)
  std::vector<LevelNetworkStage>* stages = nullptr;  // appended to, one per level call
  std::vector<LevelResult>* results = nullptr;       // appended to: features and heads, in the level's order
};

// The volume_net::LevelNetwork of engine/nn/coarse_to_fine.h from the net: per level the voxels are sorted
// (ops::sort_unique: the U-Net's maps need sorted sets), the U-Net and heads run on the sorted rows, and
// features (c4) and occupancy logits come back in the level's own order. net.levels() must match the
// pass's levels; `ctx`, `net` and the options' sinks must outlive the returned function. With the tape the
// pass hands it, the gather into sorted order, the U-Net, the heads and the gathers back to the level's
// order are recorded, so gradients reach the level input and every parameter of the level.
volume_net::LevelNetwork make_level_network(vk::Context& ctx, const SparseVoxelNet& net,
                                            const ops::FragmentGrid& grid,
                                            const LevelNetworkOptions& options = {});

}  // namespace uniplane::volume_net
