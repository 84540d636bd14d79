#include "host/volume_net/coarse_to_fine.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>

#include "engine/nn/functional_backproject.h"
#include "engine/nn/functional_rows.h"
#include "engine/nn/functional_sparse.h"
#include "engine/nn/functional_volume.h"
#include "engine/nn/rng.h"
#include "engine/ops/level_input.h"
#include "engine/ops/op_util.h"
#include "engine/ops/sparse_voxels.h"
#include "engine/vk/context.h"

namespace uniplane::volume_net {

namespace {

constexpr const char* kOp = "coarse to fine";

// The cap on the kept voxels: a seeded random subset of the selection, in input order.
ops::VoxelSelection apply_cap(vk::Context& ctx, const ops::VoxelSelection& sel, int64_t cap, uint64_t seed) {
  const int64_t m = sel.level.size();
  if (cap <= 0 || m <= cap) return sel;
  const auto keep = nn::random_keep(m, cap, seed);
  const auto coords = sel.level.coords.download<int32_t>();
  const auto rows = sel.rows.download<int32_t>();
  std::vector<int32_t> kc(static_cast<size_t>(cap) * 4), kr(static_cast<size_t>(cap));
  for (size_t i = 0; i < keep.size(); ++i) {
    const size_t r = size_t(keep[i]);
    kr[i] = rows[r];
    std::copy_n(coords.begin() + std::ptrdiff_t(4 * r), 4, kc.begin() + std::ptrdiff_t(4 * i));
  }
  ops::VoxelSelection out;
  out.level.stride = sel.level.stride;
  out.level.coords = Tensor::from(ctx, {cap, 4}, kc, "capped_coords");
  out.rows = Tensor::from(ctx, {cap}, kr, "capped_rows");
  return out;
}

}  // namespace

std::vector<CoarseToFineLevel> run_coarse_to_fine(vk::Context& ctx, const ops::FragmentGrid& grid,
                                                  const std::vector<LevelImages>& images,
                                                  const LevelNetwork& network, const CoarseToFineOptions& o,
                                                  nn::Tape* tape) {
  ops::require(!o.strides.empty(), kOp, "no levels given");
  ops::require(images.size() == o.strides.size(), kOp,
               std::to_string(images.size()) + " image levels given for " + std::to_string(o.strides.size()) +
                   " levels");
  ops::require(o.caps.empty() || o.caps.size() == o.strides.size(), kOp,
               "caps must be empty or one per level (" + std::to_string(o.strides.size()) + ")");
  for (size_t l = 1; l < o.strides.size(); ++l)
    ops::require(o.strides[l - 1] == 2 * o.strides[l], kOp,
                 "each stride must be half the one before (level " + std::to_string(l) + ")");
  ops::require(bool(network), kOp, "no network given");
  std::vector<CoarseToFineLevel> out;
  for (size_t l = 0; l < o.strides.size(); ++l) {
    CoarseToFineLevel level;
    Tensor parent;
    {
      vk::Recorder rec(ctx);
      if (l == 0) {
        level.voxels = ops::dense_level(ctx, rec, grid, o.strides[0]);
      } else {
        const CoarseToFineLevel& prev = out.back();
        level.voxels = ops::split_children(rec, prev.kept.level);
        const Tensor& feats = prev.output.features;
        const int64_t m = prev.kept.level.size();
        if (feats.defined() && feats.dim(1) > 0) {
          const Tensor kept_feats = m > 0
                                        ? nn::gather_rows(rec, tape, feats, prev.kept.rows)
                                        : Tensor::empty(ctx, {0, feats.dim(1)}, DType::f32, "kept_features");
          parent = nn::repeat_children(rec, tape, kept_feats);
        }
      }
      ops::FragmentGrid sample_grid = grid;
      if (o.centre_samples)
        for (double& x : sample_grid.origin) x += 0.5 * (o.strides[l] - 1) * grid.voxel_size;
      ops::BackprojectOptions bopt;
      const LevelImages& im = images[l];
      if (o.frustum_views && im.features.defined() && im.features.rank() == 4) {  // else backproject refuses
        ops::require(im.image_width > 0 && im.image_height > 0, kOp,
                     "frustum_views needs the image size of level " + std::to_string(l));
        bopt.valid_box = ops::image_frustum_box(int(im.features.dim(2)), int(im.features.dim(1)),
                                                im.image_width, im.image_height);
      }
      level.backprojected =
          nn::backproject(rec, tape, sample_grid, level.voxels, images[l].features, images[l].views, bopt);
      level.input = nn::level_input(rec, tape, parent, level.backprojected);
      if (im.colour.defined()) {
        // The colours' cameras map to their own pixel centres, so the image's border is half a pixel out.
        ops::BackprojectOptions copt;
        copt.valid_box =
            std::array<double, 4>{-0.5, -0.5, double(im.colour.dim(2)) - 0.5, double(im.colour.dim(1)) - 0.5};
        const ops::BackprojectResult c =
            ops::backproject(rec, sample_grid, level.voxels, im.colour, im.colour_views, copt);
        level.input =
            nn::concat_columns(rec, tape, level.input, nn::concat_columns(rec, nullptr, c.mean, c.std));
      }
      rec.submit_and_wait();
    }
    Tensor mask;
    {
      vk::Recorder rec(ctx);
      level.output = network(rec, tape, l, level.voxels, level.input);
      ops::require(level.output.logits.defined() && level.output.logits.shape() == Shape{level.voxels.size()},
                   kOp, "the network's logits must be (N) for level " + std::to_string(l));
      ops::require(!level.output.features.defined() || (level.output.features.rank() == 2 &&
                                                        level.output.features.dim(0) == level.voxels.size()),
                   kOp, "the network's features must be (N, F) for level " + std::to_string(l));
      const Tensor& keep_logits =
          level.output.keep_logits.defined() ? level.output.keep_logits : level.output.logits;
      ops::require(keep_logits.shape() == Shape{level.voxels.size()}, kOp,
                   "the network's keep logits must be (N) for level " + std::to_string(l));
      mask = ops::keep_mask(rec, keep_logits, level.backprojected.count, o.logit_threshold, o.min_views);
      rec.submit_and_wait();
    }
    const ops::VoxelSelection by_rule = ops::select_voxels(ctx, level.voxels, mask);
    level.kept_by_rule = by_rule.level.size();
    const int64_t cap = o.caps.empty() ? 0 : o.caps[l];
    level.kept = apply_cap(ctx, by_rule, cap, o.seed ^ (0xA24BAED4963EE407ull * (l + 1)));
    out.push_back(std::move(level));
  }
  return out;
}

OracleOccupancy::OracleOccupancy(const ops::FragmentGrid& grid,
                                 const std::vector<ops::OccupancyLevel>& levels) {
  for (const auto& gt : levels) {
    Level l;
    l.stride = gt.stride;
    l.dims = ops::level_dims(grid, gt.stride);
    l.occupied.assign(size_t(l.dims[0]) * size_t(l.dims[1]) * size_t(l.dims[2]), 0);
    for (const auto& c : gt.coords) {
      const int32_t i = c[0] / gt.stride, j = c[1] / gt.stride, k = c[2] / gt.stride;
      ops::require(
          c[0] % gt.stride == 0 && c[1] % gt.stride == 0 && c[2] % gt.stride == 0 && i >= 0 && j >= 0 &&
              k >= 0 && i < l.dims[0] && j < l.dims[1] && k < l.dims[2],
          kOp, "occupancy ground truth voxel off its level grid (stride " + std::to_string(gt.stride) + ")");
      l.occupied[(size_t(k) * size_t(l.dims[1]) + size_t(j)) * size_t(l.dims[0]) + size_t(i)] = 1;
    }
    levels_.push_back(std::move(l));
  }
}

bool OracleOccupancy::occupied(int stride, int32_t x, int32_t y, int32_t z) const {
  for (const Level& l : levels_) {
    if (l.stride != stride) continue;
    if (x % stride != 0 || y % stride != 0 || z % stride != 0 || x < 0 || y < 0 || z < 0) return false;
    const int32_t i = x / stride, j = y / stride, k = z / stride;
    if (i >= l.dims[0] || j >= l.dims[1] || k >= l.dims[2]) return false;
    return l.occupied[(size_t(k) * size_t(l.dims[1]) + size_t(j)) * size_t(l.dims[0]) + size_t(i)] != 0;
  }
  throw Error(std::string(kOp) + ": no occupancy ground truth at stride " + std::to_string(stride));
}

Tensor OracleOccupancy::logits(vk::Context& ctx, const ops::VoxelLevel& level) const {
  const int64_t n = level.size();
  std::vector<float> logits(static_cast<size_t>(n));
  if (n > 0) {
    const auto c = level.coords.download<int32_t>();
    for (int64_t v = 0; v < n; ++v) {
      const size_t r = 4 * size_t(v);
      logits[size_t(v)] = occupied(level.stride, c[r], c[r + 1], c[r + 2]) ? 1.0f : -1.0f;
    }
  }
  return Tensor::from(ctx, {n}, logits, "oracle_logits");
}

LevelNetwork OracleOccupancy::network(vk::Context& ctx) const {
  return [this, &ctx](vk::Recorder&, nn::Tape*, size_t, const ops::VoxelLevel& voxels, const Tensor& input) {
    return LevelOutput{input, logits(ctx, voxels)};
  };
}

}  // namespace uniplane::volume_net
