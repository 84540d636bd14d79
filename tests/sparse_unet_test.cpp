// The per-level sparse U-Net and its heads (host/volume_net/sparse_unet.h) on tiny voxel sets (a few
// hundred voxels of a curved surface patch plus an isolated voxel in an odd-sized 23 x 19 x 17 grid, odd
// widths, SPVCNN's point branch on and off): output shapes and parameter names; the forward against the
// double-precision reference (tests/reference/sparse_unet, built from the op references) within 1e-4 · max|y|
// + 1e-3 |y|; the tape's gradients of the input and of parameters across the network against central finite
// differences of the reference (h = 1e-5) within 2e-3 · max|g| + 2e-2 |g|; the LevelNetwork adapter's sorting
// and un-sorting; a safetensors round trip; and the whole coarse-to-fine pass
// (host/volume_net/coarse_to_fine) with the U-Net's own logits on a small rendered box room, which must
// finish with finite outputs.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <random>

#include "engine/nn/checkpoint.h"
#include "engine/nn/functional_linear.h"
#include "engine/nn/functional_losses.h"
#include "engine/nn/rng.h"
#include "engine/ops/sparse_voxels.h"
#include "host/fragments/backproject_view.h"
#include "host/volume_net/sparse_unet.h"
#include "tests/reference/compare.h"
#include "tests/reference/linear.h"
#include "tests/reference/losses.h"
#include "tests/reference/sparse_unet.h"
#include "tests/support/box_room.h"
#include "tests/support/random_vectors.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::max_abs;
using test::random_floats;
using test::widen;
using volume_net::SparseUNetConfig;
using volume_net::SparseVoxelNet;

class SparseUNet : public test::VkTest {};

// One level with every head; odd widths (c4 + c0 and c3 + c1 projections, and stage1's c0 -> c1).
SparseUNetConfig small_config() {
  SparseUNetConfig c;
  c.widths = {4, 8, 12, 8, 6};
  c.ratios = {1};
  c.input_channels = {5};
  c.norm_groups = 2;
  c.norm_eps = 1e-3;
  c.embedding_channels = 3;
  c.head_hidden = 5;
  return c;
}

ops::FragmentGrid small_grid() {
  ops::FragmentGrid g;
  g.dims = {23, 19, 17};
  return g;
}

// A curved surface patch z = f(x, y), two voxels thick in places, and an isolated voxel (no neighbours).
std::vector<int32_t> patch_coords() {
  std::vector<int32_t> c;
  for (int x = 1; x < 21; ++x)
    for (int y = 2; y < 16; ++y) {
      if ((x * 7 + y * 3) % 5 == 0) continue;  // holes
      const int z = 4 + int(std::lround(3.0 * std::sin(0.3 * x) * std::cos(0.25 * y)));
      c.insert(c.end(), {x, y, z, 0});
      if ((x + y) % 4 == 0) c.insert(c.end(), {x, y, z + 1, 0});
    }
  c.insert(c.end(), {20, 1, 15, 0});
  return c;
}

ops::SparseVoxels sorted_set(vk::Context& ctx, const std::vector<int32_t>& c) {
  const Tensor coords = Tensor::from(ctx, {int64_t(c.size() / 4), 4}, c, "coords");
  return ops::sort_unique(ctx, coords, 1).set;
}

ref::PlainKernelMap plain(const ops::KernelMap& m) {
  return {m.kernel_volume, m.n_in, m.n_out, m.nbr.download<int32_t>()};
}

std::vector<ref::Coord> coords_of(const ops::SparseVoxels& s) {
  const auto c = s.coords.download<int32_t>();
  std::vector<ref::Coord> out(c.size() / 4);
  for (size_t i = 0; i < out.size(); ++i) out[i] = {c[4 * i], c[4 * i + 1], c[4 * i + 2], c[4 * i + 3]};
  return out;
}

// The GPU's kernel maps as arrays; the point map rebuilt by the reference from the coordinates.
ref::SparseUNetMapsRef plain_maps(const volume_net::UNetMaps& m) {
  ref::SparseUNetMapsRef r;
  if (m.points)
    r.points = ref::point_voxel_map(small_grid(), coords_of(m.s0), m.s0.stride, coords_of(m.s2), m.s2.stride);
  r.n[0] = m.s0.size();
  r.n[1] = m.s1.size();
  r.n[2] = m.s2.size();
  for (int i = 0; i < 3; ++i) r.subm[i] = plain(*m.subm[i]);
  for (int i = 0; i < 2; ++i) {
    r.down[i] = plain(*m.down[i]);
    r.up[i] = plain(*m.up[i]);
  }
  return r;
}

ref::ParamValues download_params(const SparseVoxelNet& net) {
  ref::ParamValues p;
  for (const nn::Parameter* q : net.arena().parameters()) p[q->name] = widen(q->value.download<float>());
  return p;
}

// The heads of the reference: occupancy, normal, offset, centre, embedding, each (rows, k).
struct RefOutputs {
  std::vector<double> features, occupancy, normal, offset, center, embedding;
};

std::vector<double> ref_linear(const ref::ParamValues& p, const std::string& name,
                               const std::vector<double>& x, int64_t rows, int64_t in, int64_t out,
                               ops::Activation act) {
  return ref::linear(x, rows, p.at(name + ".weight"), p.at(name + ".bias"), in, out, act);
}

std::vector<double> ref_mlp(const ref::ParamValues& p, const std::string& name, const std::vector<double>& x,
                            int64_t rows, int64_t in, int64_t hidden, int64_t out) {
  const auto h = ref_linear(p, name + ".fc0", x, rows, in, hidden, ops::Activation::relu);
  return ref_linear(p, name + ".fc1", h, rows, hidden, out, ops::Activation::none);
}

RefOutputs reference(const SparseUNetConfig& c, const ref::ParamValues& p, const ref::SparseUNetMapsRef& maps,
                     const std::vector<double>& x) {
  ref::SparseUNetShapeRef s{c.input_channels[0], c.level_widths(0), c.norm_groups, c.norm_eps,
                            c.point_branch};
  RefOutputs o;
  o.features = ref::sparse_unet(s, p, "sp_convs.0.", maps, x);
  const int64_t n = maps.n[0], c4 = s.c[4], h = c.finest_head_hidden();
  o.occupancy = ref_linear(p, "occ_preds.0", o.features, n, c4, 1, ops::Activation::none);
  o.normal = ref_mlp(p, "normal_pred", o.features, n, c4, h, 3);
  o.offset = ref_mlp(p, "offset_pred", o.features, n, c4, h, 1);
  o.center = ref_mlp(p, "center_pred", o.features, n, c4, h, 3);
  o.embedding =
      ref_linear(p, "embedding_pred", o.features, n, c4, c.embedding_channels, ops::Activation::none);
  return o;
}

TEST_F(SparseUNet, ShapesAndParameterNames) {
  const SparseUNetConfig config = small_config();
  SparseVoxelNet net(config);
  net.materialize(ctx(), 5);
  const auto& arena = net.arena();
  EXPECT_EQ(arena.at("sp_convs.0.stem.0.kernel").shape, (Shape{27, 5, 4}));
  EXPECT_EQ(arena.at("sp_convs.0.stem.1.weight").shape, (Shape{4}));
  EXPECT_EQ(arena.at("sp_convs.0.stage1.0.net.0.kernel").shape, (Shape{8, 4, 4}));
  EXPECT_EQ(arena.at("sp_convs.0.stage1.1.downsample.0.kernel").shape, (Shape{1, 4, 8}));
  EXPECT_EQ(arena.find("sp_convs.0.stage1.2.downsample.0.kernel"), nullptr);  // 8 -> 8: identity shortcut
  EXPECT_EQ(arena.at("sp_convs.0.up1.0.net.0.kernel").shape, (Shape{8, 12, 8}));
  EXPECT_EQ(arena.at("sp_convs.0.up1.1.0.net.0.kernel").shape, (Shape{27, 16, 8}));
  EXPECT_EQ(arena.at("sp_convs.0.up2.1.0.downsample.0.kernel").shape, (Shape{1, 10, 6}));
  EXPECT_EQ(arena.at("sp_convs.0.point_transforms.0.0.weight").shape, (Shape{12, 4}));
  EXPECT_EQ(arena.at("sp_convs.0.point_transforms.1.1.weight").shape, (Shape{6}));
  EXPECT_EQ(arena.at("occ_preds.0.weight").shape, (Shape{1, 6}));
  EXPECT_EQ(arena.at("normal_pred.fc0.weight").shape, (Shape{5, 6}));
  EXPECT_EQ(arena.at("embedding_pred.weight").shape, (Shape{3, 6}));

  const ops::SparseVoxels set = sorted_set(ctx(), patch_coords());
  const int64_t n = set.size();
  ASSERT_GT(n, 200);
  ASSERT_LT(n, 400);
  nn::Rng rng(1);
  const Tensor x = Tensor::from(ctx(), {n, 5}, random_floats(rng, size_t(n * 5)), "x");
  ops::KernelMapCache cache(ctx(), {small_grid()});
  vk::Recorder rec(ctx());
  const volume_net::LevelResult r = net.forward(rec, nullptr, cache, small_grid(), 0, set, x);
  rec.submit_and_wait();
  EXPECT_EQ(r.features.shape(), (Shape{n, 6}));
  EXPECT_EQ(r.heads.occupancy.shape(), (Shape{n}));
  EXPECT_EQ(r.heads.normal.shape(), (Shape{n, 3}));
  EXPECT_EQ(r.heads.offset.shape(), (Shape{n, 1}));
  EXPECT_EQ(r.heads.center.shape(), (Shape{n, 3}));
  EXPECT_EQ(r.heads.embedding.shape(), (Shape{n, 3}));
  // A coarser level has only occupancy.
  SparseUNetConfig two = config;
  two.ratios = {1, 1};
  two.input_channels = {5, 5};
  SparseVoxelNet net2(two);
  net2.materialize(ctx(), 5);
  vk::Recorder rec2(ctx());
  const volume_net::LevelResult r0 = net2.forward(rec2, nullptr, cache, small_grid(), 0, set, x);
  rec2.submit_and_wait();
  EXPECT_TRUE(r0.heads.occupancy.defined());
  EXPECT_FALSE(r0.heads.normal.defined());
  EXPECT_FALSE(r0.heads.embedding.defined());
}

void forward_matches_reference(vk::Context& ctx, bool point_branch) {
  SparseUNetConfig config = small_config();
  config.point_branch = point_branch;
  SparseVoxelNet net(config);
  net.materialize(ctx, 7);
  const ops::SparseVoxels set = sorted_set(ctx, patch_coords());
  const int64_t n = set.size();
  nn::Rng rng(2);
  const auto xv = random_floats(rng, size_t(n * 5));
  const Tensor x = Tensor::from(ctx, {n, 5}, xv, "x");
  ops::KernelMapCache cache(ctx, {small_grid()});
  vk::Recorder rec(ctx);
  const volume_net::UNetMaps maps = net.build_maps(rec, cache, small_grid(), set);
  const Tensor f = net.unet(0).forward(rec, nullptr, maps, x);
  const volume_net::LevelHeads h = net.heads(rec, nullptr, 0, f);
  rec.submit_and_wait();
  EXPECT_GT(maps.s2.size(), 1);  // the coarsest stage is not trivial
  const RefOutputs want = reference(config, download_params(net), plain_maps(maps), widen(xv));
  const auto check = [](const Tensor& got, const std::vector<double>& w, const char* what) {
    EXPECT_TRUE(ref::all_close(got.download<float>(), w, 1e-4 * std::max(1.0, max_abs(w)), 1e-3)) << what;
  };
  check(f, want.features, "features");
  check(h.occupancy, want.occupancy, "occupancy");
  check(h.normal, want.normal, "normal");
  check(h.offset, want.offset, "offset");
  check(h.center, want.center, "center");
  check(h.embedding, want.embedding, "embedding");
}

TEST_F(SparseUNet, ForwardMatchesReference) {
  forward_matches_reference(ctx(), true);
}

TEST_F(SparseUNet, ForwardMatchesReferenceWithoutPointBranch) {
  forward_matches_reference(ctx(), false);
}

TEST_F(SparseUNet, GradientsMatchFiniteDifferences) {
  const SparseUNetConfig config = small_config();
  SparseVoxelNet net(config);
  net.materialize(ctx(), 11);
  const ops::SparseVoxels set = sorted_set(ctx(), patch_coords());
  const int64_t n = set.size();
  nn::Rng rng(3);
  const auto xv = random_floats(rng, size_t(n * 5));
  const auto t_features = random_floats(rng, size_t(n * 6)), t_occ = random_floats(rng, size_t(n)),
             t_normal = random_floats(rng, size_t(n * 3)), t_emb = random_floats(rng, size_t(n * 3));
  const Tensor x = Tensor::from(ctx(), {n, 5}, xv, "x");
  ops::KernelMapCache cache(ctx(), {small_grid()});
  volume_net::UNetMaps maps;
  {
    vk::Recorder rec(ctx());
    maps = net.build_maps(rec, cache, small_grid(), set);
    rec.submit_and_wait();
  }
  nn::Tape tape(ctx());
  tape.track(net.arena());
  tape.track(x);
  vk::Recorder rec(ctx());
  net.zero_grad(rec);
  const Tensor f = net.unet(0).forward(rec, &tape, maps, x);
  const volume_net::LevelHeads h = net.heads(rec, &tape, 0, f);
  const auto tensor = [&](const std::vector<float>& v, Shape s) {
    return Tensor::from(ctx(), s, v, "target");
  };
  const Tensor loss = nn::weighted_sum(
      rec, &tape,
      nn::weighted_sum(rec, &tape, nn::mse_loss(rec, &tape, f, tensor(t_features, {n, 6})), 1,
                       nn::mse_loss(rec, &tape, h.occupancy, tensor(t_occ, {n})), 1),
      1,
      nn::weighted_sum(rec, &tape, nn::mse_loss(rec, &tape, h.normal, tensor(t_normal, {n, 3})), 1,
                       nn::mse_loss(rec, &tape, h.embedding, tensor(t_emb, {n, 3})), 1),
      1);
  tape.backward(rec, loss);
  rec.submit_and_wait();

  ref::ParamValues params = download_params(net);
  std::vector<double> xd = widen(xv);
  const ref::SparseUNetMapsRef pm = plain_maps(maps);
  const auto ref_loss = [&] {
    const RefOutputs o = reference(config, params, pm, xd);
    return ref::mse(o.features, widen(t_features)) + ref::mse(o.occupancy, widen(t_occ)) +
           ref::mse(o.normal, widen(t_normal)) + ref::mse(o.embedding, widen(t_emb));
  };
  const double l0 = ref_loss();
  EXPECT_NEAR(loss.download<float>()[0], l0, 1e-4 * std::max(1.0, l0));

  // Central differences of a few entries of each checked tensor.
  const auto check = [&](std::vector<double>& values, const std::vector<float>& got, const std::string& what,
                         int samples) {
    std::mt19937 pick(17);
    std::vector<size_t> at;
    std::vector<double> g;
    for (int s = 0; s < samples; ++s) {
      at.push_back(size_t(pick() % values.size()));
      g.push_back(got[at.back()]);
    }
    const std::vector<double> fd = ref::central_difference_in_place(values, 1e-5, ref_loss, at);
    const double scale = max_abs(fd);
    EXPECT_GT(scale, 0) << what << ": no gradient reached it";
    std::vector<float> gf(g.begin(), g.end());
    EXPECT_TRUE(ref::all_close(gf, fd, 2e-3 * scale, 2e-2)) << what;
  };
  const Tensor* dx = tape.find_grad(x);
  ASSERT_NE(dx, nullptr);
  check(xd, dx->download<float>(), "input", 12);
  for (const char* name :
       {"sp_convs.0.stem.0.kernel", "sp_convs.0.stem.1.weight", "sp_convs.0.stage1.0.net.0.kernel",
        "sp_convs.0.stage1.1.downsample.0.kernel", "sp_convs.0.stage2.2.net.4.bias",
        "sp_convs.0.up1.0.net.0.kernel", "sp_convs.0.up2.1.0.net.3.kernel", "sp_convs.0.up2.1.1.net.1.weight",
        "sp_convs.0.point_transforms.0.0.weight", "sp_convs.0.point_transforms.1.1.bias",
        "occ_preds.0.weight", "normal_pred.fc0.weight", "embedding_pred.bias"}) {
    const nn::Parameter& p = net.arena().at(name);
    check(params.at(name), p.grad.download<float>(), name, 6);
  }
  tape.clear();
}

TEST_F(SparseUNet, LevelNetworkSortsAndRestoresTheLevelOrder) {
  SparseUNetConfig config = small_config();
  SparseVoxelNet net(config);
  net.materialize(ctx(), 13);
  auto coords = patch_coords();
  // Dedupe by sorting once on the GPU, then shuffle the rows: the level order the adapter must keep.
  const ops::SparseVoxels set = sorted_set(ctx(), coords);
  const auto sorted = set.coords.download<int32_t>();
  const int64_t n = set.size();
  std::vector<size_t> order(static_cast<size_t>(n));
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937(4));
  std::vector<int32_t> shuffled;
  nn::Rng rng(5);
  const auto xs = random_floats(rng, size_t(n * 5));
  std::vector<float> xl(xs.size());
  for (size_t r = 0; r < order.size(); ++r) {
    shuffled.insert(shuffled.end(), sorted.begin() + std::ptrdiff_t(4 * order[r]),
                    sorted.begin() + std::ptrdiff_t(4 * order[r] + 4));
    std::copy_n(xs.begin() + std::ptrdiff_t(5 * order[r]), 5, xl.begin() + std::ptrdiff_t(5 * r));
  }
  ops::VoxelLevel level{1, Tensor::from(ctx(), {n, 4}, shuffled, "level")};
  std::vector<volume_net::LevelResult> results;
  volume_net::LevelNetworkOptions lo;
  lo.results = &results;
  const volume_net::LevelNetwork network = volume_net::make_level_network(ctx(), net, small_grid(), lo);
  vk::Recorder rec(ctx());
  const volume_net::LevelOutput out =
      network(rec, nullptr, 0, level, Tensor::from(ctx(), {n, 5}, xl, "input"));
  rec.submit_and_wait();
  ASSERT_EQ(results.size(), 1u);

  ops::KernelMapCache cache(ctx(), {small_grid()});
  vk::Recorder rec2(ctx());
  const auto direct =
      net.forward(rec2, nullptr, cache, small_grid(), 0, set, Tensor::from(ctx(), {n, 5}, xs, "x"));
  rec2.submit_and_wait();
  const auto df = direct.features.download<float>(), dl = direct.heads.occupancy.download<float>(),
             dn = direct.heads.normal.download<float>();
  const auto gf = out.features.download<float>(), gl = out.logits.download<float>(),
             gn = results[0].heads.normal.download<float>();
  for (size_t r = 0; r < order.size(); ++r) {
    for (size_t k = 0; k < 6; ++k) ASSERT_EQ(gf[6 * r + k], df[6 * order[r] + k]) << "row " << r;
    ASSERT_EQ(gl[r], dl[order[r]]) << "row " << r;
    for (size_t k = 0; k < 3; ++k) ASSERT_EQ(gn[3 * r + k], dn[3 * order[r] + k]) << "row " << r;
  }
}

TEST_F(SparseUNet, SafetensorsRoundTrip) {
  SparseVoxelNet a(small_config()), b(small_config());
  a.materialize(ctx(), 21);
  b.materialize(ctx(), 22);
  test::TempDir dir("sparse_unet");
  const std::string path = (dir.path() / "unet.safetensors").string();
  nn::save_checkpoint(path, a.arena(), nullptr, {3, small_config().to_json()});
  const nn::CheckpointInfo info = nn::load_checkpoint(path, b.arena(), nullptr);
  EXPECT_EQ(info.step, 3);
  EXPECT_EQ(SparseUNetConfig::from_json(info.config, "checkpoint").to_json(), small_config().to_json());
  for (const nn::Parameter* p : a.arena().parameters())
    EXPECT_EQ(p->value.download<float>(), b.arena().at(p->name).value.download<float>()) << p->name;
}

TEST_F(SparseUNet, ConfigRejectsBadFields) {
  EXPECT_THROW(SparseUNetConfig::from_json({{"widths", {32, 64}}}, "t.json"), Error);
  EXPECT_THROW(SparseUNetConfig::from_json({{"norm_groups", 7}}, "t.json"), Error);    // 32 % 7
  EXPECT_THROW(SparseUNetConfig::from_json({{"ratios", {1, 0.5}}}, "t.json"), Error);  // 3 input widths
  EXPECT_THROW(SparseUNetConfig::from_json({{"colour", 1}}, "t.json"), Error);
  const SparseUNetConfig paper = SparseUNetConfig::preset("paper");
  EXPECT_EQ(paper.level_widths(2), (std::array<int64_t, 5>{8, 16, 32, 24, 24}));
  EXPECT_EQ(SparseUNetConfig::from_json(paper.to_json(), "t.json").to_json(), paper.to_json());
}

// The coarse-to-fine pass over a 32³ fragment at 5 cm of a small rendered box room, 9 views, with the
// tiny preset's U-Net pruning by its own logits.
TEST_F(SparseUNet, CoarseToFinePassWithTheUNet) {
  const test::BoxRoom room = [] {
    test::BoxRoom r;
    r.size = {1.5, 1.4, 1.2};
    r.solids.push_back({{0.9, 0.8, 0.0}, {1.3, 1.2, 0.4}});
    return r;
  }();
  ops::FragmentGrid grid;
  grid.origin = {-0.05, -0.05, -0.05};
  grid.voxel_size = 0.05;
  grid.dims = {32, 32, 32};
  const int w = 64, hgt = 48;
  Eigen::Matrix3d K;
  K << 0.8 * w, 0, (w - 1) / 2.0, 0, 0.8 * w, (hgt - 1) / 2.0, 0, 0, 1;
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 9; ++i) {
    const double yaw = (10.0 + 20.0 * i) * M_PI / 180;
    const Eigen::Vector3d eye(0.3 + 0.05 * i, 0.35, 0.8);
    poses.push_back(test::look_at(eye, eye + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), -0.4)));
  }
  nn::Rng rng(6);
  std::vector<volume_net::LevelImages> images;
  for (int factor : {4, 2, 1}) {  // 2 channels per level: the tiny preset's inputs (6, 14, 14)
    volume_net::LevelImages level;
    level.image_width = w;
    level.image_height = hgt;
    const int iw = w / factor, ih = hgt / factor;
    // Features: the rendered depth (nearest pixel) and a random channel.
    std::vector<float> f;
    for (size_t v = 0; v < poses.size(); ++v) {
      const auto d = test::render_depth(room, K, poses[v], w, hgt);
      for (int y = 0; y < ih; ++y)
        for (int x = 0; x < iw; ++x)
          f.insert(f.end(), {d[size_t(y * factor * w + x * factor)], float(rng.uniform(-1, 1))});
    }
    level.features = Tensor::from(ctx(), {9, ih, iw, 2}, f, "features");
    for (const auto& pose : poses) level.views.push_back(host::backproject_view(K, pose, factor));
    images.push_back(std::move(level));
  }
  SparseVoxelNet net(SparseUNetConfig::tiny());
  net.materialize(ctx(), 8);
  std::vector<volume_net::LevelResult> results;
  volume_net::LevelNetworkOptions lo;
  lo.results = &results;
  const auto levels = volume_net::run_coarse_to_fine(ctx(), grid, images,
                                                     volume_net::make_level_network(ctx(), net, grid, lo));
  ASSERT_EQ(levels.size(), 3u);
  ASSERT_EQ(results.size(), 3u);
  EXPECT_EQ(levels[0].voxels.size(), 8 * 8 * 8);
  for (size_t l = 0; l < 3; ++l) {
    const auto& lv = levels[l];
    std::printf("level %zu: %lld voxels, %lld kept\n", l, static_cast<long long>(lv.voxels.size()),
                static_cast<long long>(lv.kept.level.size()));
    if (l > 0) {
      EXPECT_EQ(lv.voxels.size(), 8 * levels[l - 1].kept.level.size());
    }
    EXPECT_EQ(lv.output.features.shape(), (Shape{lv.voxels.size(), 8}));
    for (const Tensor* t : {&lv.output.features, &lv.output.logits})
      for (float v : t->download<float>()) ASSERT_TRUE(std::isfinite(v)) << "level " << l;
  }
  EXPECT_GT(levels[2].voxels.size(), 0);  // the pass reached the finest level with voxels
  for (const Tensor* t : {&results[2].heads.normal, &results[2].heads.offset, &results[2].heads.center,
                          &results[2].heads.embedding}) {
    ASSERT_TRUE(t->defined());
    EXPECT_EQ(t->dim(0), levels[2].voxels.size());
    for (float v : t->download<float>()) ASSERT_TRUE(std::isfinite(v));
  }
}

}  // namespace
}  // namespace uniplane
