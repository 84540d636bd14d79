#include "host/volume_net/sparse_unet.h"

#include <chrono>
#include <string>

#include "engine/nn/functional_elementwise.h"
#include "engine/nn/functional_point_voxel.h"
#include "engine/nn/functional_rows.h"
#include "engine/nn/functional_sparse.h"
#include "engine/ops/sparse_voxels.h"
#include "engine/util/error.h"
#include "engine/vk/context.h"
#include "engine/vk/recorder.h"

namespace uniplane::volume_net {

namespace {

double elapsed_ms(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() * 1e3;
}

// Entries of the map that are not -1: the gathered rows a conv multiplies.
double map_pairs(const ops::KernelMap& m) {
  if (m.kernel_volume == 1) return double(m.n_out);
  double pairs = 0;
  for (int32_t r : m.nbr.download<int32_t>()) pairs += r >= 0;
  return pairs;
}

double conv_flops(const SparseConv& c, const ops::KernelMap& m) {
  return 2.0 * map_pairs(m) * double(c.cin()) * double(c.cout());
}

}  // namespace

UNetMaps build_unet_maps(vk::Recorder& rec, ops::KernelMapCache& cache, const ops::SparseVoxels& set,
                         const ops::FragmentGrid* point_grid) {
  UNetMaps m;
  m.s0 = set;
  const ops::Downsampled& d0 = cache.down(set);
  m.s1 = d0.out;
  const ops::Downsampled& d1 = cache.down(m.s1);
  m.s2 = d1.out;
  m.down[0] = &d0.map;
  m.down[1] = &d1.map;
  m.up[0] = &cache.up(m.s0);
  m.up[1] = &cache.up(m.s1);
  const ops::SparseVoxels* sets[3] = {&m.s0, &m.s1, &m.s2};
  for (int i = 0; i < 3; ++i) {
    m.subm[i] = &cache.submanifold(rec, *sets[i]);
    m.identity[i] = &cache.identity(rec, *sets[i]);
  }
  if (point_grid) m.points = ops::point_voxel_map(rec, *point_grid, m.s0, m.s2);
  return m;
}

SparseUNet::SparseUNet(int64_t in_channels, const std::array<int64_t, 5>& c, const NormOptions& norm,
                       bool point_branch)
    : in_channels_(in_channels), widths_(c), point_branch_(point_branch) {
  stem_ = &add_module<ConvBlock>("stem", 27, in_channels, c[0], norm, /*nested=*/false);
  auto& stage1 = add_module<nn::Module>("stage1");
  down1_ = &stage1.add_module<ConvBlock>("0", 8, c[0], c[0], norm);
  res1a_ = &stage1.add_module<ResidualBlock>("1", c[0], c[1], norm);
  res1b_ = &stage1.add_module<ResidualBlock>("2", c[1], c[1], norm);
  auto& stage2 = add_module<nn::Module>("stage2");
  down2_ = &stage2.add_module<ConvBlock>("0", 8, c[1], c[1], norm);
  res2a_ = &stage2.add_module<ResidualBlock>("1", c[1], c[2], norm);
  res2b_ = &stage2.add_module<ResidualBlock>("2", c[2], c[2], norm);
  auto& up1 = add_module<nn::Module>("up1");
  up1_ = &up1.add_module<ConvBlock>("0", 8, c[2], c[3], norm);
  auto& up1_res = up1.add_module<nn::Module>("1");
  res3a_ = &up1_res.add_module<ResidualBlock>("0", c[3] + c[1], c[3], norm);
  res3b_ = &up1_res.add_module<ResidualBlock>("1", c[3], c[3], norm);
  auto& up2 = add_module<nn::Module>("up2");
  up2_ = &up2.add_module<ConvBlock>("0", 8, c[3], c[4], norm);
  auto& up2_res = up2.add_module<nn::Module>("1");
  res4a_ = &up2_res.add_module<ResidualBlock>("0", c[4] + c[0], c[4], norm);
  res4b_ = &up2_res.add_module<ResidualBlock>("1", c[4], c[4], norm);
  if (point_branch) {
    auto& pt = add_module<nn::Module>("point_transforms");
    point0_ = &pt.add_module<PointTransform>("0", c[0], c[2], norm);
    point1_ = &pt.add_module<PointTransform>("1", c[2], c[4], norm);
  }
}

Tensor SparseUNet::forward(vk::Recorder& rec, nn::Tape* tape, const UNetMaps& m, const Tensor& x) const {
  if (x.rank() != 2 || x.dim(0) != m.s0.size() || x.dim(1) != in_channels_)
    throw Error("sparse U-Net: input is " + shape_string(x.shape()) + ", expected (" +
                std::to_string(m.s0.size()) + ", " + std::to_string(in_channels_) + ")");
  const Tensor x0 = stem_->forward(rec, tape, x, *m.subm[0]);
  Tensor x1 = down1_->forward(rec, tape, x0, *m.down[0]);
  x1 = res1a_->forward(rec, tape, x1, *m.subm[1], *m.identity[1]);
  x1 = res1b_->forward(rec, tape, x1, *m.subm[1], *m.identity[1]);
  Tensor x2 = down2_->forward(rec, tape, x1, *m.down[1]);
  x2 = res2a_->forward(rec, tape, x2, *m.subm[2], *m.identity[2]);
  x2 = res2b_->forward(rec, tape, x2, *m.subm[2], *m.identity[2]);
  Tensor z1;
  if (point_branch_) {
    if (!m.points)
      throw Error("sparse U-Net: the point branch needs the point map (build_unet_maps point_grid)");
    z1 = nn::add(rec, tape, nn::devoxelize(rec, tape, *m.points, x2), point0_->forward(rec, tape, x0));
    x2 = nn::voxelize_mean(rec, tape, *m.points, z1);
  }
  Tensor y3 = up1_->forward(rec, tape, x2, *m.up[1]);
  y3 = nn::concat_columns(rec, tape, y3, x1);
  y3 = res3a_->forward(rec, tape, y3, *m.subm[1], *m.identity[1]);
  y3 = res3b_->forward(rec, tape, y3, *m.subm[1], *m.identity[1]);
  Tensor y4 = up2_->forward(rec, tape, y3, *m.up[0]);
  y4 = nn::concat_columns(rec, tape, y4, x0);
  y4 = res4a_->forward(rec, tape, y4, *m.subm[0], *m.identity[0]);
  y4 = res4b_->forward(rec, tape, y4, *m.subm[0], *m.identity[0]);
  return point_branch_ ? nn::add(rec, tape, y4, point1_->forward(rec, tape, z1)) : y4;
}

std::vector<SparseUNet::ConvUse> SparseUNet::convs(const UNetMaps& m) const {
  std::vector<ConvUse> out;
  const auto res = [&](const ResidualBlock& b, int set) {
    out.push_back({&b.conv1(), m.subm[set]});
    out.push_back({&b.conv2(), m.subm[set]});
    if (b.projection()) out.push_back({b.projection(), m.identity[set]});
  };
  out.push_back({&stem_->conv(), m.subm[0]});
  out.push_back({&down1_->conv(), m.down[0]});
  res(*res1a_, 1);
  res(*res1b_, 1);
  out.push_back({&down2_->conv(), m.down[1]});
  res(*res2a_, 2);
  res(*res2b_, 2);
  out.push_back({&up1_->conv(), m.up[1]});
  res(*res3a_, 1);
  res(*res3b_, 1);
  out.push_back({&up2_->conv(), m.up[0]});
  res(*res4a_, 0);
  res(*res4b_, 0);
  return out;
}

double SparseUNet::forward_flops(const UNetMaps& m) const {
  double f = 0;
  for (const ConvUse& c : convs(m)) f += conv_flops(*c.conv, *c.map);
  if (point_branch_) f += 2.0 * double(m.s0.size()) * double(widths_[2] * (widths_[0] + widths_[4]));
  return f;
}

SparseVoxelNet::SparseVoxelNet(const SparseUNetConfig& config) : config_(config) {
  config_.validate("sparse U-Net config");
  const NormOptions norm{config_.norm_groups, config_.norm_eps};
  auto& sp_convs = add_module<nn::Module>("sp_convs");
  auto& occ = add_module<nn::Module>("occ_preds");
  for (size_t l = 0; l < config_.levels(); ++l) {
    const auto c = config_.level_widths(l);
    unets_.push_back(&sp_convs.add_module<SparseUNet>(std::to_string(l), config_.input_channels[l], c, norm,
                                                      config_.point_branch));
    occupancy_.push_back(&occ.add_module<nn::Linear>(std::to_string(l), c[4], 1));
  }
  const int64_t c4 = config_.level_widths(config_.levels() - 1)[4], h = config_.finest_head_hidden();
  normal_ = &add_module<nn::Mlp>("normal_pred", std::vector<int64_t>{c4, h, 3});
  offset_ = &add_module<nn::Mlp>("offset_pred", std::vector<int64_t>{c4, h, 1});
  center_ = &add_module<nn::Mlp>("center_pred", std::vector<int64_t>{c4, h, 3});
  embedding_ = &add_module<nn::Linear>("embedding_pred", c4, config_.embedding_channels);
}

LevelHeads SparseVoxelNet::heads(vk::Recorder& rec, nn::Tape* tape, size_t level, const Tensor& f) const {
  LevelHeads h;
  h.occupancy = occupancy_.at(level)->forward(rec, f, tape).reshape({f.dim(0)});
  if (finest(level)) {
    h.normal = normal_->forward(rec, f, tape);
    h.offset = offset_->forward(rec, f, tape);
    h.center = center_->forward(rec, f, tape);
    h.embedding = embedding_->forward(rec, f, tape);
  }
  return h;
}

double SparseVoxelNet::heads_flops(size_t level, int64_t rows) const {
  double f = 2.0 * double(rows) * double(occupancy_.at(level)->in_features());
  if (finest(level))
    f += normal_->forward_flops(rows) + offset_->forward_flops(rows) + center_->forward_flops(rows) +
         2.0 * double(rows) * double(embedding_->in_features() * embedding_->out_features());
  return f;
}

UNetMaps SparseVoxelNet::build_maps(vk::Recorder& rec, ops::KernelMapCache& cache,
                                    const ops::FragmentGrid& grid, const ops::SparseVoxels& set) const {
  return build_unet_maps(rec, cache, set, config_.point_branch ? &grid : nullptr);
}

LevelResult SparseVoxelNet::forward(vk::Recorder& rec, nn::Tape* tape, ops::KernelMapCache& cache,
                                    const ops::FragmentGrid& grid, size_t level, const ops::SparseVoxels& set,
                                    const Tensor& input) const {
  const UNetMaps maps = build_maps(rec, cache, grid, set);
  LevelResult r;
  r.features = unet(level).forward(rec, tape, maps, input);
  r.heads = heads(rec, tape, level, r.features);
  return r;
}

volume_net::LevelNetwork make_level_network(vk::Context& ctx, const SparseVoxelNet& net,
                                            const ops::FragmentGrid& grid, const LevelNetworkOptions& o) {
  if (o.count_flops && !o.separate_submissions)
    throw Error("sparse U-Net level network: count_flops needs separate_submissions");
  return [&ctx, &net, grid, o](vk::Recorder& rec, nn::Tape* tape, size_t level, const ops::VoxelLevel& voxels,
                               const Tensor& input) {
    if (level >= net.levels())
      throw Error("sparse U-Net level network: level " + std::to_string(level) + " of a " +
                  std::to_string(net.levels()) + "-level net");
    const int64_t n = voxels.size();
    const int64_t c4 = net.unet(level).out_channels();
    LevelNetworkStage stage;
    stage.voxels = n;
    if (n == 0) {  // nothing kept at the level before: empty outputs, no dispatch
      if (o.stages) o.stages->push_back(stage);
      LevelResult empty{Tensor::empty(ctx, {0, c4}, DType::f32, "unet.features"), {}};
      empty.heads.occupancy = Tensor::empty(ctx, {0}, DType::f32, "occupancy");
      if (o.results) o.results->push_back(empty);
      return volume_net::LevelOutput{empty.features, empty.heads.occupancy};
    }
    auto t0 = std::chrono::steady_clock::now();
    const ops::SortedVoxels sorted = ops::sort_unique(ctx, voxels.coords, voxels.stride);
    if (sorted.set.size() != n)
      throw Error("sparse U-Net level network: level " + std::to_string(level) + " has duplicate voxels");
    ops::KernelMapCacheOptions co;
    co.grid = grid;
    ops::KernelMapCache cache(ctx, co);
    // With separate submissions each stage gets its own recorder, submitted and timed; else all go to rec.
    auto stage_run = [&](double& ms, auto&& record) {
      if (!o.separate_submissions) return record(rec);
      vk::Recorder own(ctx);
      auto out = record(own);
      own.submit_and_wait();
      ms = elapsed_ms(t0);
      t0 = std::chrono::steady_clock::now();
      return out;
    };
    const UNetMaps maps =
        stage_run(stage.maps_ms, [&](vk::Recorder& r) { return net.build_maps(r, cache, grid, sorted.set); });
    const Tensor features = stage_run(stage.unet_ms, [&](vk::Recorder& r) {
      return net.unet(level).forward(r, tape, maps, nn::gather_rows(r, tape, input, sorted.first));
    });
    LevelHeads heads =
        stage_run(stage.heads_ms, [&](vk::Recorder& r) { return net.heads(r, tape, level, features); });
    if (o.count_flops) {
      stage.unet_flops = net.unet(level).forward_flops(maps);
      stage.heads_flops = net.heads_flops(level, n);
    }
    // Back to the level's order.
    LevelResult result;
    result.features = nn::gather_rows(rec, tape, features, sorted.inverse);
    result.heads.occupancy =
        nn::gather_rows(rec, tape, heads.occupancy.reshape({n, 1}), sorted.inverse).reshape({n});
    for (auto [from, to] : {std::pair{&heads.normal, &result.heads.normal},
                            {&heads.offset, &result.heads.offset},
                            {&heads.center, &result.heads.center},
                            {&heads.embedding, &result.heads.embedding}})
      if (from->defined()) *to = nn::gather_rows(rec, tape, *from, sorted.inverse);
    if (o.stages) o.stages->push_back(stage);
    if (o.results) o.results->push_back(result);
    return volume_net::LevelOutput{result.features, result.heads.occupancy};
  };
}

}  // namespace uniplane::volume_net
