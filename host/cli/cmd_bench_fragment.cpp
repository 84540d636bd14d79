// `uniplane bench fragment-forward` (registered by cmd_bench.cpp): the full 3-level coarse-to-fine
// forward on one fragment (issue 6, point 7): a generated room (host/synth) rendered at the backbone's
// size from 9 views along a camera path, the `small` backbone's feature maps (or random maps of the same
// shapes), back-projection, the sparse U-Net and heads per level (host/volume_net), pruning by the
// network's own logits (or, with --oracle, by the TSDF occupancy ground truth so the level sizes are
// realistic). Per level: voxels in, kept, wall ms per stage and the U-Net's GFLOP/s, beside the Eigen
// gather-GEMM-scatter peer (tools/bench/sparse_conv_peer) running the same convolutions on the same maps.
#include <Eigen/Geometry>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <random>

#include "engine/nn/coarse_to_fine.h"
#include "engine/ops/tsdf_occupancy.h"
#include "engine/vk/error.h"
#include "engine/vk/recorder.h"
#include "host/backbone/mnasnet_fpn.h"
#include "host/cli/commands.h"
#include "host/fragments/backproject_view.h"
#include "host/fragments/fragment_volume.h"
#include "host/synth/camera_path.h"
#include "host/synth/gpu_renderer.h"
#include "host/synth/scene_generator.h"
#include "host/volume_net/sparse_unet.h"
#include "tools/bench/bench_util.h"
#include "tools/bench/sparse_conv_peer.h"

namespace uniplane::cli {

namespace {

using Clock = std::chrono::steady_clock;

struct FragmentBenchOptions {
  std::string unet_config = "paper";
  std::string backbone_config = "small";
  bool random_maps = false;
  bool oracle = false;
  uint64_t scene_seed = 3;
  int views = 9;
  int frame_step = 10;  // frames of the 30 fps camera path between views
  int repeats = 3;
  int peer_threads = 2;
  bool no_peer = false;
};

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count() * 1e3;
}

struct Rendered {
  std::vector<host::CameraView> views;
  std::vector<host::synth::RenderedFrame> frames;
};

Rendered render_views(vk::Context& ctx, const FragmentBenchOptions& o, int width, int height) {
  const host::synth::SynthScene scene = host::synth::generate_scene(o.scene_seed);
  const auto path = host::synth::camera_path(scene, o.views * o.frame_step, o.scene_seed);
  host::synth::SynthRenderer renderer(ctx, scene);
  Rendered r;
  const Eigen::Matrix3d K = host::synth::scannet_like_K(width, height);
  for (int v = 0; v < o.views; ++v) {
    const Eigen::Matrix4d& pose = path[size_t(v * o.frame_step)];
    r.views.push_back({pose, K, width, height});
    r.frames.push_back(renderer.render(pose, K, width, height, {}));
  }
  return r;
}

// Feature maps (V, H/f, W/f, C) at f = 16, 8, 4 with the views' K scaled to them.
std::vector<nn::LevelImages> level_images(vk::Context& ctx, const FragmentBenchOptions& o, const Rendered& r,
                                          const backbone::MnasFpnConfig& bc, double& backbone_ms) {
  const int64_t n = int64_t(r.views.size()), h = bc.height, w = bc.width;
  std::vector<Tensor> maps(3);
  if (o.random_maps) {
    const auto d = bc.depths();
    const int64_t ch[3] = {d[4], d[3], d[2]}, f[3] = {16, 8, 4};
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1, 1);
    for (int l = 0; l < 3; ++l) {
      std::vector<float> v(size_t(n * (h / f[l]) * (w / f[l]) * ch[l]));
      for (float& x : v) x = u(rng);
      maps[size_t(l)] = Tensor::from(ctx, {n, h / f[l], w / f[l], ch[l]}, v, "random_map");
    }
  } else {
    backbone::MnasFpn net(bc);
    net.materialize(ctx, 1);
    // ImageNet normalisation, as PlanarRecon does before the backbone.
    const float mean[3] = {0.485f, 0.456f, 0.406f}, stdv[3] = {0.229f, 0.224f, 0.225f};
    std::vector<float> img;
    for (const auto& f : r.frames)
      for (size_t i = 0; i < f.rgb.size(); ++i)
        img.push_back((f.rgb[i] / 255.0f - mean[i % 3]) / stdv[i % 3]);
    const Tensor x = Tensor::from(ctx, {n, h, w, 3}, img, "images");
    for (int rep = 0; rep < 2; ++rep) {  // the first run builds the pipelines
      const auto t0 = Clock::now();
      vk::Recorder rec(ctx);
      const backbone::FpnOutputs y = net.forward(rec, x);
      rec.submit_and_wait();
      backbone_ms = ms_since(t0);
      maps = {y.coarse, y.mid, y.fine};
    }
  }
  std::vector<nn::LevelImages> images;
  const double factor[3] = {16, 8, 4};
  for (int l = 0; l < 3; ++l) {
    nn::LevelImages li;
    li.features = maps[size_t(l)];
    li.image_width = int(w);
    li.image_height = int(h);
    for (const host::CameraView& v : r.views)
      li.views.push_back(host::backproject_view(v.K, v.pose, factor[l]));
    images.push_back(std::move(li));
  }
  return images;
}

std::vector<ops::OccupancyLevel> occupancy_truth(vk::Context& ctx, const Rendered& r,
                                                 const ops::FragmentGrid& g) {
  std::vector<ops::DepthFrame> frames;
  for (size_t v = 0; v < r.views.size(); ++v) {
    ops::DepthFrame d;
    d.width = r.frames[v].width;
    d.height = r.frames[v].height;
    d.depth = r.frames[v].depth;
    for (float& z : d.depth)
      if (z > 3.0f) z = 0;  // PlanarRecon drops depth beyond 3 m
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) d.view.K[size_t(3 * i + j)] = r.views[v].K(i, j);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) d.view.camera_to_world[size_t(4 * i + j)] = r.views[v].pose(i, j);
    frames.push_back(std::move(d));
  }
  ops::OccupancyOptions oo;
  oo.origin = g.origin;
  oo.finest_voxel_size = g.voxel_size;
  for (int a = 0; a < 3; ++a) oo.finest_dims[size_t(a)] = g.dims[size_t(a)];
  oo.strides = {4, 2, 1};
  return ops::fuse_occupancy_levels(ctx, frames, oo);
}

struct LevelFigures {
  int64_t voxels = 0, kept = 0;
  std::vector<double> input_ms, maps_ms, unet_ms, heads_ms;
  double unet_flops = 0, heads_flops = 0, peer_ms = 0;
};

// The Eigen peer on the U-Net's convolutions of one level: the sum of their median forward times.
double peer_unet_ms(vk::Context& ctx, const volume_net::SparseUNet& unet, const ops::SparseVoxels& set,
                    const ops::FragmentGrid& grid, int threads) {
  ops::KernelMapCache cache(ctx, {grid});
  volume_net::UNetMaps maps;
  {
    vk::Recorder rec(ctx);
    maps = volume_net::build_unet_maps(rec, cache, set);
    rec.submit_and_wait();
  }
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-1, 1);
  double total = 0;
  for (const auto& c : unet.convs(maps)) {
    const std::vector<int32_t> nbr = c.map->nbr.download<int32_t>();
    std::vector<float> x(size_t(c.map->n_in * c.conv->cin())), dz(size_t(c.map->n_out * c.conv->cout()));
    for (float& v : x) v = u(rng);
    for (float& v : dz) v = u(rng);
    const std::vector<float> w = c.conv->kernel().value.download<float>();
    bench::PeerSparseProblem p{
        c.map->kernel_volume, c.map->n_in, c.map->n_out, c.conv->cin(), c.conv->cout(), &nbr, &x, &w, &dz};
    total += bench::median(bench::eigen_sparse_conv(p, 1, threads).forward_s) * 1e3;
  }
  return total;
}

void run_fragment_bench(vk::Context& ctx, const FragmentBenchOptions& o, std::ostream& out) {
  if (o.views < 2 || o.repeats < 1 || o.frame_step < 1)
    throw Error("bench fragment-forward: --views must be >= 2, --repeats and --frame-step >= 1");
  const volume_net::SparseUNetConfig config = volume_net::load_sparse_unet_config(o.unet_config);
  if (config.levels() != 3) throw Error("bench fragment-forward: the U-Net config must have 3 levels");
  const backbone::MnasFpnConfig bc = backbone::MnasFpnConfig::preset(o.backbone_config);
  const Rendered r = render_views(ctx, o, int(bc.width), int(bc.height));
  host::FragmentConfig fc;
  const host::VolumePlacement place =
      host::place_fragment_volume(host::frustum_union(r.views, fc.frustum_depth_m), fc);
  ops::FragmentGrid grid;
  for (int a = 0; a < 3; ++a) {
    grid.origin[size_t(a)] = place.origin_m[a];
    grid.dims[size_t(a)] = fc.volume_voxels[size_t(a)];
  }
  grid.voxel_size = fc.voxel_size_m;
  double backbone_ms = 0;
  const auto images = level_images(ctx, o, r, bc, backbone_ms);
  volume_net::SparseVoxelNet net(config);
  net.materialize(ctx, 1);
  std::unique_ptr<nn::OracleOccupancy> oracle;
  if (o.oracle) oracle = std::make_unique<nn::OracleOccupancy>(grid, occupancy_truth(ctx, r, grid));

  out << "bench fragment-forward: scene seed " << o.scene_seed << ", " << o.views << " views at " << bc.width
      << "x" << bc.height << ", fragment " << grid.dims[0] << "^3 at " << grid.voxel_size * 100
      << " cm, U-Net " << config.to_json().dump() << " (" << net.arena().numel() << " parameters), "
      << (o.random_maps ? "random feature maps"
                        : "small backbone maps (" + bench::fmt("%.1f", backbone_ms) + " ms)")
      << ", pruning by " << (o.oracle ? "the TSDF occupancy ground truth (--oracle)" : "the network's logits")
      << "; wall ms, median of " << o.repeats << " after a warm-up, on " << ctx.caps().name << "\n";

  std::vector<LevelFigures> figs(3);
  std::vector<double> totals;
  std::vector<ops::SparseVoxels> last_sets(3);
  for (int rep = 0; rep <= o.repeats; ++rep) {
    std::vector<volume_net::LevelNetworkStage> stages;
    volume_net::LevelNetworkOptions lo;
    lo.separate_submissions = true;
    lo.count_flops = rep == 0;
    lo.stages = &stages;
    const nn::LevelNetwork inner = volume_net::make_level_network(ctx, net, grid, lo);
    std::vector<double> input_ms;
    auto mark = Clock::now();
    const auto t0 = mark;
    const nn::LevelNetwork timed = [&](vk::Recorder& rec, size_t l, const ops::VoxelLevel& v,
                                       const Tensor& in) {
      input_ms.push_back(ms_since(mark));  // split, back-projection, level input (+ the last keep rule)
      nn::LevelOutput y = inner(rec, l, v, in);
      if (oracle) y.logits = oracle->logits(ctx, v);
      mark = Clock::now();
      return y;
    };
    const auto levels = nn::run_coarse_to_fine(ctx, grid, images, timed);
    const double total = ms_since(t0);
    if (rep == 0) {
      for (size_t l = 0; l < 3; ++l) {
        figs[l].voxels = levels[l].voxels.size();
        figs[l].kept = levels[l].kept.level.size();
        figs[l].unet_flops = stages[l].unet_flops;
        figs[l].heads_flops = stages[l].heads_flops;
        if (!o.no_peer && levels[l].voxels.size() > 0)
          last_sets[l] = ops::sort_unique(ctx, levels[l].voxels.coords, levels[l].voxels.stride).set;
      }
      continue;
    }
    totals.push_back(total);
    for (size_t l = 0; l < 3; ++l) {
      figs[l].input_ms.push_back(input_ms[l]);
      figs[l].maps_ms.push_back(stages[l].maps_ms);
      figs[l].unet_ms.push_back(stages[l].unet_ms);
      figs[l].heads_ms.push_back(stages[l].heads_ms);
    }
  }
  out << "level stride voxels_in kept  input_ms maps_ms unet_ms heads_ms  unet_GFLOP unet_GFLOP/s";
  if (!o.no_peer) out << "  eigen_convs_ms ratio(eigen/ours)";
  out << "\n";
  double unet_total = 0, peer_total = 0;
  for (size_t l = 0; l < 3; ++l) {
    LevelFigures& f = figs[l];
    const double unet_ms = bench::median(f.unet_ms);
    unet_total += unet_ms;
    out << bench::fmt("%5.0f", double(l)) << bench::fmt("%7.0f", double(4 >> l))
        << bench::fmt("%10.0f", double(f.voxels)) << bench::fmt("%6.0f", double(f.kept))
        << bench::fmt("%10.1f", bench::median(f.input_ms)) << bench::fmt("%8.1f", bench::median(f.maps_ms))
        << bench::fmt("%8.1f", unet_ms) << bench::fmt("%9.1f", bench::median(f.heads_ms))
        << bench::fmt("%12.3f", f.unet_flops * 1e-9)
        << bench::fmt("%13.2f", unet_ms > 0 ? f.unet_flops / (unet_ms * 1e-3) * 1e-9 : 0);
    if (!o.no_peer) {
      f.peer_ms =
          last_sets[l].size() > 0 ? peer_unet_ms(ctx, net.unet(l), last_sets[l], grid, o.peer_threads) : 0;
      peer_total += f.peer_ms;
      out << bench::fmt("%16.1f", f.peer_ms) << bench::fmt("%18.2f", unet_ms > 0 ? f.peer_ms / unet_ms : 0);
    }
    out << "\n";
  }
  out << "total per fragment: " << bench::fmt("%.1f", bench::median(totals)) << " ms (3D part; backbone "
      << (o.random_maps ? "skipped"
                        : bench::fmt("%.1f", backbone_ms) + " ms for " + std::to_string(o.views) + " views")
      << "), U-Net " << bench::fmt("%.1f", unet_total) << " ms";
  if (!o.no_peer)
    out << "; Eigen peer (" << o.peer_threads
        << " threads, the same convolutions on the same maps, forward only, "
        << "norms and ReLUs not included) " << bench::fmt("%.1f", peer_total) << " ms";
  out << "\n  FLOPs count the gathered pairs of each map (2 · pairs · Cin · Cout), convolutions only; "
         "input_ms "
         "= split + back-projection + level input (+ the previous level's keep rule)\n";
}

}  // namespace

void add_bench_fragment(CLI::App& bench, GlobalOptions& g) {
  auto o = std::make_shared<FragmentBenchOptions>();
  auto* cmd = bench.add_subcommand("fragment-forward",
                                   "Full 3-level coarse-to-fine forward on one rendered fragment: backbone "
                                   "maps, back-projection, sparse U-Net + heads per level, pruning");
  cmd->add_option("--config", o->unet_config, "U-Net config: paper, tiny, or a JSON file")
      ->capture_default_str();
  cmd->add_option("--backbone", o->backbone_config, "Backbone preset (small or paper)")
      ->capture_default_str();
  cmd->add_flag("--random-maps", o->random_maps,
                "Random feature maps of the backbone's shapes (no backbone)");
  cmd->add_flag("--oracle", o->oracle, "Prune with the TSDF occupancy ground truth (realistic level sizes)");
  cmd->add_option("--seed", o->scene_seed, "Generated scene and camera path seed")->capture_default_str();
  cmd->add_option("--views", o->views, "Views per fragment")->capture_default_str();
  cmd->add_option("--frame-step", o->frame_step, "Camera-path frames (30 fps) between views")
      ->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "Timed repeats after one warm-up (median reported)")
      ->capture_default_str();
  cmd->add_option("--peer-threads", o->peer_threads, "OpenMP threads of the Eigen peer")
      ->capture_default_str();
  cmd->add_flag("--no-peer", o->no_peer, "Skip the Eigen peer");
  cmd->callback([o, &g] {
    vk::Context ctx(context_options(g));
    run_fragment_bench(ctx, *o, std::cout);
    finish_profile(ctx, g);
  });
}

}  // namespace uniplane::cli
