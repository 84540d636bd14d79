// The coarse-to-fine pass (engine/nn/coarse_to_fine.h) with oracle pruning (issue 6, "Done when"): a box
// room with a solid box is rendered to 9 depth maps (640x480), the occupancy ground truth is TSDF-fused
// per level (engine/ops/tsdf_occupancy.h), and the pass over the 96³ fragment at 4 cm, with logits from
// that ground truth, must keep >= 95% of the ground-truth-occupied finest voxels while discarding most of
// the free space (the defaults: nested ground truth, centre samples, the view test in the image's
// frame; PlanarRecon's conventions are measured beside them). Also: the keep rule matches a host recount at
// every level, children inherit their parent's input row, and the training caps keep a seeded, repeatable
// subset of the rule's voxels.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <set>
#include <string>
#include <utility>

#include "engine/ops/tsdf_occupancy.h"
#include "host/fragments/backproject_view.h"
#include "host/volume_net/coarse_to_fine.h"
#include "tests/support/box_room.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using Key = std::array<int32_t, 3>;
using test::VkTest;

constexpr int kWidth = 640, kHeight = 480;

class CoarseToFine : public VkTest {};

struct Fixture {
  ops::FragmentGrid grid;
  std::vector<ops::DepthFrame> frames;
  std::vector<volume_net::LevelImages> images;  // per level: features at 1/16, 1/8, 1/4
};

Fixture make_fixture(vk::Context& ctx) {
  test::BoxRoom room;
  room.size = {3.2, 2.8, 2.6};
  room.solids.push_back({{1.9, 1.7, 0.0}, {2.6, 2.4, 0.8}});
  Fixture f;
  f.grid.origin = {-0.3, -0.5, -0.2};  // 3.84 m cube: the room and a margin
  Eigen::Matrix3d K;
  K << 0.8 * kWidth, 0, (kWidth - 1) / 2.0, 0, 0.8 * kWidth, (kHeight - 1) / 2.0, 0, 0, 1;
  // Keyframes as PlanarRecon picks them (a turn of 15° or a move of 0.1 m): the camera walks 0.1 m and
  // turns 15° per view, 120° in all, looking slightly down.
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 9; ++i) {
    const double yaw = (20.0 + 15.0 * i) * M_PI / 180;
    const Eigen::Vector3d eye(0.8 + 0.1 * i, 0.7, 1.4);
    const Eigen::Vector3d target = eye + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), -0.35);
    poses.push_back(test::look_at(eye, target));
    f.frames.push_back({kWidth, kHeight, test::render_depth(room, K, poses.back(), kWidth, kHeight),
                        test::tsdf_view(K, poses.back())});
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int factor : {16, 8, 4}) {
    volume_net::LevelImages level;
    const int w = kWidth / factor, h = kHeight / factor, c = 4;
    std::vector<float> feats(size_t(9 * w * h * c));
    for (float& x : feats) x = u(rng);
    level.features = Tensor::from(ctx, {9, h, w, c}, feats, "features");
    level.image_width = kWidth;
    level.image_height = kHeight;
    for (const auto& pose : poses) level.views.push_back(host::backproject_view(K, pose, factor));
    f.images.push_back(std::move(level));
  }
  return f;
}

std::vector<Key> keys_of(const ops::VoxelLevel& level) {
  const auto c = level.coords.download<int32_t>();
  std::vector<Key> out(c.size() / 4);
  for (size_t i = 0; i < out.size(); ++i) out[i] = {c[4 * i], c[4 * i + 1], c[4 * i + 2]};
  return out;
}

// The level's TSDF (as fuse_occupancy_levels fuses it), to say why a voxel is not occupied.
ops::TsdfHostVolume level_tsdf(vk::Context& ctx, const Fixture& f, int stride, bool centre) {
  ops::TsdfGrid g{f.grid.origin, f.grid.voxel_size * stride, {96 / stride, 96 / stride, 96 / stride}};
  if (centre)
    for (double& o : g.origin) o += 0.5 * (stride - 1) * f.grid.voxel_size;
  ops::TsdfOptions opt;
  opt.truncation = 3 * g.voxel_size;
  ops::TsdfVolume vol(ctx, g, opt);
  vk::Recorder rec(ctx);
  vol.reset(rec);
  std::vector<Tensor> depths;
  for (const auto& fr : f.frames) {
    depths.push_back(Tensor::from(ctx, {fr.height, fr.width}, fr.depth, "depth"));
    vol.integrate(rec, depths.back(), fr.view);
  }
  rec.submit_and_wait();
  return vol.download();
}

// The conventions of a pass: nested ground truth, centre samples, the view test in the image's frame.
struct Convention {
  bool nest = true, centre = true, frustum = true;  // the defaults
  std::string name() const {
    return std::string(nest ? "nested" : "per-level") + " gt, " + (centre ? "centre" : "corner") +
           " samples, " + (frustum ? "image-frustum" : "feature-map") + " view test";
  }
};

struct PassStats {
  int64_t voxels[3] = {0, 0, 0}, gt[3] = {0, 0, 0}, kept[3] = {0, 0, 0};
  double recall = 0;          // kept finest voxels / ground-truth-occupied finest voxels
  double free_discarded = 0;  // free finest voxels that are not candidates at the finest level
  int64_t lost_unseen[3] = {0, 0,
                            0};  // ancestor (or itself) at that level not occupied, seen by <= 1 depth map
  int64_t lost_tsdf[3] = {0, 0, 0};   // ... not occupied with weight > 1: |tsdf| >= 1 at its sample point
  int64_t lost_views[3] = {0, 0, 0};  // ... occupied but seen by < 2 views in that level's feature maps
};

PassStats oracle_pass(vk::Context& ctx, const Fixture& f, const Convention& conv) {
  const bool nest = conv.nest, centre = conv.centre;
  ops::OccupancyOptions oopt;
  oopt.origin = f.grid.origin;
  oopt.strides = {4, 2, 1};
  oopt.nest_finer_levels = nest;
  oopt.centre_samples = centre;
  const auto gt = ops::fuse_occupancy_levels(ctx, f.frames, oopt);
  const volume_net::OracleOccupancy oracle(f.grid, gt);
  volume_net::CoarseToFineOptions copt;
  copt.centre_samples = centre;
  copt.frustum_views = conv.frustum;
  const auto levels = volume_net::run_coarse_to_fine(ctx, f.grid, f.images, oracle.network(ctx), copt);
  PassStats st;
  EXPECT_EQ(levels.size(), 3u);
  if (levels.size() != 3) return st;
  EXPECT_EQ(levels[0].voxels.size(), 24 * 24 * 24);

  std::printf("%s\nlevel stride voxels gt_occupied gt_among_voxels kept recall(kept/gt_occupied)\n",
              conv.name().c_str());
  std::vector<std::map<Key, int32_t>> rows(3);  // voxel -> row, per level
  std::vector<std::vector<int32_t>> counts;
  for (size_t l = 0; l < 3; ++l) {
    const auto& lv = levels[l];
    const auto keys = keys_of(lv.voxels);
    counts.push_back(lv.backprojected.count.download<int32_t>());
    for (size_t i = 0; i < keys.size(); ++i) rows[l][keys[i]] = int32_t(i);
    // The keep rule recounted on the host: oracle occupied and seen by >= 2 views.
    std::set<Key> want;
    int64_t gt_among = 0;
    for (size_t i = 0; i < keys.size(); ++i) {
      const bool occ = oracle.occupied(lv.voxels.stride, keys[i][0], keys[i][1], keys[i][2]);
      gt_among += occ;
      if (occ && counts[l][i] >= 2) want.insert(keys[i]);
    }
    const auto kept = keys_of(lv.kept.level);
    EXPECT_EQ(std::set<Key>(kept.begin(), kept.end()), want) << "level " << l;
    EXPECT_EQ(lv.kept_by_rule, int64_t(kept.size()));
    st.voxels[l] = lv.voxels.size();
    st.gt[l] = int64_t(gt[l].coords.size());
    st.kept[l] = int64_t(kept.size());
    std::printf("%zu %d %lld %zu %lld %zu %.4f\n", l, lv.voxels.stride, (long long)lv.voxels.size(),
                gt[l].coords.size(), (long long)gt_among, kept.size(),
                double(kept.size()) / double(gt[l].coords.size()));
  }
  // Children inherit their parent's whole input row (the level-0 input is the first 10 columns at level 1).
  {
    const auto in0 = levels[0].input.download<float>();
    const auto in1 = levels[1].input.download<float>();
    const auto parent_rows = levels[0].kept.rows.download<int32_t>();
    const int64_t c0 = levels[0].input.dim(1), c1 = levels[1].input.dim(1);
    EXPECT_EQ(c0, 10);
    EXPECT_EQ(c1, 20);
    for (int64_t v = 0; v < levels[1].voxels.size(); ++v)
      for (int64_t c = 0; c < c0; ++c) {
        EXPECT_EQ(in1[size_t(v * c1 + c)], in0[size_t(parent_rows[size_t(v / 8)] * c0 + c)]) << v;
        if (in1[size_t(v * c1 + c)] != in0[size_t(parent_rows[size_t(v / 8)] * c0 + c)]) return st;
      }
  }
  const auto finest = keys_of(levels[2].kept.level);
  const int64_t gt_fine = int64_t(gt[2].coords.size());
  const int64_t all = 96 * 96 * 96;
  const int64_t candidates = levels[2].voxels.size();
  int64_t candidate_occupied = 0;
  for (const auto& [k, r] : rows[2]) candidate_occupied += oracle.occupied(1, k[0], k[1], k[2]);
  st.recall = double(finest.size()) / double(gt_fine);
  st.free_discarded = 1.0 - double(candidates - candidate_occupied) / double(all - gt_fine);
  std::printf(
      "finest: gt occupied %lld, kept %zu (recall %.4f); candidates at 4 cm %lld of %lld; free space "
      "discarded before the finest level %.4f\n",
      (long long)gt_fine, finest.size(), st.recall, (long long)candidates, (long long)all, st.free_discarded);
  EXPECT_GT(gt_fine, 20000);

  // Why ground-truth-occupied finest voxels were lost: the first level (coarse to fine) at which the voxel
  // or its ancestor failed the rule, and how.
  std::vector<ops::TsdfHostVolume> tsdf;
  for (int s : {4, 2, 1}) tsdf.push_back(level_tsdf(ctx, f, s, centre));
  const std::set<Key> kept_fine(finest.begin(), finest.end());
  for (const auto& c : gt[2].coords) {
    const Key k{c[0], c[1], c[2]};
    if (kept_fine.count(k)) continue;
    for (size_t l = 0; l < 3; ++l) {
      const int s = levels[l].voxels.stride;
      const Key a{k[0] / s * s, k[1] / s * s, k[2] / s * s};
      if (!oracle.occupied(s, a[0], a[1], a[2])) {
        const size_t v = size_t(tsdf[l].index(a[0] / s, a[1] / s, a[2] / s));
        ++(tsdf[l].weight[v] > 1 ? st.lost_tsdf[l] : st.lost_unseen[l]);
        break;
      }
      const auto it = rows[l].find(a);
      EXPECT_NE(it, rows[l].end());  // its ancestors were kept, so it is a voxel of this level
      if (it == rows[l].end()) return st;
      if (counts[l][size_t(it->second)] < 2) {
        ++st.lost_views[l];
        break;
      }
    }
  }
  int64_t lost = 0;
  for (size_t l = 0; l < 3; ++l) {
    std::printf(
        "lost at level %zu: not occupied there (seen by <= 1 depth map) %lld, not occupied there "
        "(|tsdf| >= 1) %lld, seen by < 2 views %lld\n",
        l, (long long)st.lost_unseen[l], (long long)st.lost_tsdf[l], (long long)st.lost_views[l]);
    lost += st.lost_unseen[l] + st.lost_tsdf[l] + st.lost_views[l];
  }
  EXPECT_EQ(lost, gt_fine - int64_t(finest.size()));
  return st;
}

// Done when (issue 6): with occupancy from the ground-truth TSDF the pass keeps >= 95% of the
// ground-truth-occupied finest voxels and discards most free space. With the defaults (nested ground
// truth, centre samples, the view test in the image's frame) it keeps 96.8% and discards 94.8% of the
// free space before the finest level; with PlanarRecon's conventions (each level its own TSDF, corner
// samples, the view test in the feature map's frame) 90.5%, lost at the edge of the views where a coarse
// voxel's corner, or the shrunken map, is seen by fewer depth maps or views than the finer voxels of its
// cell (the printed breakdown). The PlanarRecon bound sits just under its figure, so a regression in the
// shared pieces shows there too.
TEST_F(CoarseToFine, OraclePruningKeepsOccupiedFinestVoxels) {
  const Fixture f = make_fixture(ctx());
  const PassStats planarrecon = oracle_pass(ctx(), f, Convention{false, false, false});
  const PassStats dflt = oracle_pass(ctx(), f, Convention{});
  std::printf("convention: recall per level (kept / gt occupied), kept finest, free space discarded\n");
  for (const auto& [name, st] : {std::pair{"PlanarRecon", &planarrecon}, std::pair{"default", &dflt}})
    std::printf("%s: %.4f %.4f %.4f, %lld, %.4f\n", name, double(st->kept[0]) / double(st->gt[0]),
                double(st->kept[1]) / double(st->gt[1]), double(st->kept[2]) / double(st->gt[2]),
                (long long)st->kept[2], st->free_discarded);
  EXPECT_GE(dflt.recall, 0.95);
  EXPECT_GE(planarrecon.recall, 0.90);
  for (const PassStats* st : {&planarrecon, &dflt}) EXPECT_GT(st->free_discarded, 0.94);
  for (size_t l = 0; l < 3; ++l) {
    // Nested ground truth: an occupied finest voxel's ancestors are occupied, so only views can lose it.
    EXPECT_EQ(dflt.lost_unseen[l] + dflt.lost_tsdf[l], 0);
  }
}

TEST_F(CoarseToFine, TrainingCapsKeepASeededSubset) {
  const Fixture f = make_fixture(ctx());
  ops::OccupancyOptions oopt;
  oopt.origin = f.grid.origin;
  oopt.strides = {4, 2, 1};
  const auto gt = ops::fuse_occupancy_levels(ctx(), f.frames, oopt);
  const volume_net::OracleOccupancy oracle(f.grid, gt);
  volume_net::CoarseToFineOptions opt;
  opt.caps = {1000, 4000, 9000};  // below the rule's counts at every level (PlanarRecon: 4096/16384/65536)
  opt.seed = 11;
  const auto a = volume_net::run_coarse_to_fine(ctx(), f.grid, f.images, oracle.network(ctx()), opt);
  const auto b = volume_net::run_coarse_to_fine(ctx(), f.grid, f.images, oracle.network(ctx()), opt);
  opt.seed = 12;
  const auto c = volume_net::run_coarse_to_fine(ctx(), f.grid, f.images, oracle.network(ctx()), opt);
  for (size_t l = 0; l < 3; ++l) {
    SCOPED_TRACE("level " + std::to_string(l));
    EXPECT_GT(a[l].kept_by_rule, opt.caps[l]);
    EXPECT_EQ(a[l].kept.level.size(), opt.caps[l]);
    EXPECT_EQ(keys_of(a[l].kept.level), keys_of(b[l].kept.level));
    EXPECT_EQ(a[l].kept.rows.download<int32_t>(), b[l].kept.rows.download<int32_t>());
    // The capped voxels are rule-kept voxels of the level, at their rows.
    const auto voxels = keys_of(a[l].voxels);
    const auto kept = keys_of(a[l].kept.level);
    const auto kept_rows = a[l].kept.rows.download<int32_t>();
    const auto count = a[l].backprojected.count.download<int32_t>();
    for (size_t i = 0; i < kept.size(); ++i) {
      ASSERT_EQ(voxels[size_t(kept_rows[i])], kept[i]);
      ASSERT_TRUE(oracle.occupied(a[l].voxels.stride, kept[i][0], kept[i][1], kept[i][2]));
      ASSERT_GE(count[size_t(kept_rows[i])], 2);
    }
  }
  EXPECT_NE(keys_of(a[0].kept.level), keys_of(c[0].kept.level));
  EXPECT_EQ(a[1].voxels.size(), 8 * opt.caps[0]);
  EXPECT_EQ(a[2].voxels.size(), 8 * opt.caps[1]);
  // PlanarRecon's caps do not bind on this scene (2606 / 10910 / 43442 kept by the rule).
  opt.caps = volume_net::training_caps();
  const auto t = volume_net::run_coarse_to_fine(ctx(), f.grid, f.images, oracle.network(ctx()), opt);
  for (size_t l = 0; l < 3; ++l) {
    EXPECT_LT(t[l].kept_by_rule, opt.caps[l]);
    EXPECT_EQ(t[l].kept.level.size(), t[l].kept_by_rule);
  }
}

TEST_F(CoarseToFine, RejectsBadArguments) {
  const Fixture f = make_fixture(ctx());
  const volume_net::LevelNetwork none;
  EXPECT_THROW(volume_net::run_coarse_to_fine(ctx(), f.grid, f.images, none), Error);
  const volume_net::LevelNetwork zero = [&](vk::Recorder&, nn::Tape*, size_t, const ops::VoxelLevel& v,
                                            const Tensor&) {
    return volume_net::LevelOutput{Tensor(), Tensor::empty(ctx(), {v.size() + 1}, DType::f32, "bad_logits")};
  };
  EXPECT_THROW(volume_net::run_coarse_to_fine(ctx(), f.grid, f.images, zero), Error);  // wrong logit count
  volume_net::CoarseToFineOptions opt;
  opt.strides = {4, 2};  // 2 levels for 3 image levels
  EXPECT_THROW(volume_net::run_coarse_to_fine(ctx(), f.grid, f.images, zero, opt), Error);
  opt.strides = {4, 2, 1};
  opt.caps = {10, 20};
  EXPECT_THROW(volume_net::run_coarse_to_fine(ctx(), f.grid, f.images, zero, opt), Error);
  // The image-frustum view test needs the image size; PlanarRecon's feature-map test does not.
  const volume_net::LevelNetwork keep_none = [&](vk::Recorder&, nn::Tape*, size_t, const ops::VoxelLevel& v,
                                                 const Tensor&) {
    return volume_net::LevelOutput{
        Tensor(), Tensor::from(ctx(), {v.size()}, std::vector<float>(size_t(v.size()), -1.0f), "logits")};
  };
  auto no_size = f.images;
  no_size[0].image_width = 0;
  EXPECT_NO_THROW(volume_net::run_coarse_to_fine(ctx(), f.grid, f.images, keep_none));
  EXPECT_THROW(volume_net::run_coarse_to_fine(ctx(), f.grid, no_size, keep_none), Error);
  volume_net::CoarseToFineOptions map_frame;
  map_frame.frustum_views = false;
  EXPECT_NO_THROW(volume_net::run_coarse_to_fine(ctx(), f.grid, no_size, keep_none, map_frame));
}

}  // namespace
}  // namespace uniplane
