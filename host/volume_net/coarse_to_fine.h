// The coarse-to-fine pass over one fragment (PlanarRecon's FragNet): level 0 is the dense
// grid at the coarsest stride; at each level the voxels get that level's back-projection, the network
// input is [inherited parent features | mean | std | count | depth] (engine/ops/level_input.h), the
// network gives per-voxel features and an occupancy logit, and the voxels with logit > threshold and
// seen by >= min_views views are kept (at most caps[level] of them, a seeded random subset, in training);
// each kept voxel splits into 8 children that inherit its output features for the next level.
//
// The network is a parameter (LevelNetwork), so the pass runs before the 3D network exists: the oracle
// of OracleOccupancy answers +1 / -1 from the TSDF occupancy ground truth (engine/ops/tsdf_occupancy.h).
//
// With a tape (run_coarse_to_fine's `tape`, null = no gradients, nothing extra recorded) every step that
// carries gradient is recorded: the gather of the kept parents' features and their repetition to the
// children, the back-projection (to the feature maps of LevelImages, when the tape tracks them or they
// come from a recorded op such as the backbone), the level input, and whatever the LevelNetwork records
// with the tape it is handed. The keep rule, the split and the caps carry none (they choose voxels).
//
// This is PlanarRecon's policy (levels, keep rule, training caps, the oracle), so it lives in the host;
// the generic level ops it calls are the engine's (engine/ops/volume.h, level_input.h, backproject.h and
// their tape wrappers in engine/nn).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "engine/nn/tape.h"
#include "engine/ops/backproject.h"
#include "engine/ops/tsdf_occupancy.h"
#include "engine/ops/volume.h"
#include "engine/tensor.h"

namespace uniplane::volume_net {

// One level's 2D input: (V, H, W, C) feature maps and the views with K scaled to those maps (by W /
// image_width, H / image_height), and the size of the images the maps were computed from (needed by
// CoarseToFineOptions::frustum_views).
struct LevelImages {
  Tensor features;
  std::vector<ops::BackprojectView> views;
  int image_width = 0;
  int image_height = 0;
  // Optional photo-consistency input (host/pipeline/photo_consistency.h): (V, h, w, 3) colour images
  // with their own cameras. When defined, the level input gets 6 more columns, the mean and std over
  // the views of these colours at each voxel, [level_input | colour mean | colour std]; no gradient
  // flows into them.
  Tensor colour;
  std::vector<ops::BackprojectView> colour_views;
};

struct CoarseToFineOptions {
  std::vector<int> strides{4, 2, 1};  // per level, coarsest first; each the half of the one before
  float logit_threshold = 0;          // keep logit > threshold (p > 0.5)
  int32_t min_views = 2;              // and count >= min_views (PlanarRecon: count > 1)
  // Training caps on the kept voxels per level (PlanarRecon TRAIN_NUM_SAMPLE 4096 / 16384 / 65536);
  // empty or 0 entries: no cap (inference).
  std::vector<int64_t> caps;
  uint64_t seed = 0;  // the random keep under a cap: a function of (seed, level) only
  // Back-project a voxel at the centre of its cell of finest voxels, grid.origin + (c + (stride − 1) / 2)
  // · voxel_size, instead of its corner (PlanarRecon's convention: false). A coarse voxel stands for
  // its cell, and its corner is the cell's most extreme point: at the edge of the views the corner is
  // seen by fewer views than most finer voxels of the cell, so the keep rule drops them (on the box
  // room of tests/coarse_to_fine_test.cpp, centre samples alone lift the finest recall of oracle pruning
  // from 0.905 to 0.941). Must match ops::OccupancyOptions::centre_samples of the ground truth.
  bool centre_samples = true;
  // The view-count test in the original image's frame: a view sees a voxel when the voxel projects into
  // the image (ops::image_frustum_box of LevelImages::image_width, image_height); projections between
  // the map's last texel centres and the image border read the border texels. PlanarRecon (false)
  // counts a view only inside the span of the map's texel centres, [0, W-1] x [0, H-1] map pixels,
  // which leaves out the last (factor − 0.5) image pixels on the right and bottom: 15.5 of 640 at the
  // 1/16 map, where the depth maps of the ground truth do see (the box room: alone 0.905 -> 0.936, with
  // nested ground truth and centre samples 0.946 -> 0.968).
  bool frustum_views = true;
};

// PlanarRecon's TRAIN_NUM_SAMPLE for the 16 / 8 / 4 cm levels.
inline std::vector<int64_t> training_caps() {
  return {4096, 16384, 65536};
}

// What the network gives for a level's voxels: features (N, F) f32 inherited by the children of kept
// voxels, logits (N) f32. keep_logits, when defined ((N) f32), replaces `logits` in the keep rule only: a
// keep decided by something other than the network (the occupancy ground truth during training, so the
// voxel sets do not depend on the parameters), while `logits` stays the network's for the loss.
struct LevelOutput {
  Tensor features;
  Tensor logits;
  Tensor keep_logits;
};
// Called with the level index, the level's voxels and their input (N, Cin), both ready (their work
// submitted and finished); records into `rec`, and onto `tape` when it is not null (the pass's tape).
using LevelNetwork = std::function<LevelOutput(vk::Recorder& rec, nn::Tape* tape, size_t level,
                                               const ops::VoxelLevel& voxels, const Tensor& input)>;

struct CoarseToFineLevel {
  ops::VoxelLevel voxels;  // this level's voxels (the dense grid, or the children of the level before)
  ops::BackprojectResult backprojected;
  Tensor input;  // (N, Cin)
  LevelOutput output;
  int64_t kept_by_rule = 0;  // voxels passing logit and view-count rules, before any cap
  ops::VoxelSelection kept;  // after the cap: coordinates and rows into `voxels`
};

// Runs every level; submits and waits (the kept counts size the next level). images.size() must equal
// options.strides.size(). With a tape, records the backward of every level (see the top of this file);
// the tape's backward then runs in a recorder of the caller's, after this returns.
std::vector<CoarseToFineLevel> run_coarse_to_fine(vk::Context& ctx, const ops::FragmentGrid& grid,
                                                  const std::vector<LevelImages>& images,
                                                  const LevelNetwork& network,
                                                  const CoarseToFineOptions& options = {},
                                                  nn::Tape* tape = nullptr);

// Logits from the occupancy ground truth: +1 for a voxel occupied at its level's stride, -1 otherwise
// (outside the fragment too).
class OracleOccupancy {
 public:
  OracleOccupancy(const ops::FragmentGrid& grid, const std::vector<ops::OccupancyLevel>& levels);
  // (N) f32 logits for the voxels of `level` (its stride must be one of the ground-truth levels);
  // downloads the coordinates, so their producer must have finished.
  Tensor logits(vk::Context& ctx, const ops::VoxelLevel& level) const;
  bool occupied(int stride, int32_t x, int32_t y, int32_t z) const;
  // A LevelNetwork that passes the input through as features and answers the oracle's logits.
  LevelNetwork network(vk::Context& ctx) const;

 private:
  struct Level {
    int stride = 1;
    std::array<int32_t, 3> dims{};
    std::vector<uint8_t> occupied;  // (nz, ny, nx) of the level grid
  };
  std::vector<Level> levels_;
};

}  // namespace uniplane::volume_net
