// `uniplane bench fragment-forward` (registered by cmd_bench.cpp): the fragment pipeline's forward
// (host/pipeline) on one rendered fragment of a generated room (host/synth) at the backbone's size: the
// backbone's feature maps (or random maps of the same shapes), back-projection, the sparse U-Net and heads
// per level, pruning by the network's own logits (or, with --oracle, by the TSDF occupancy ground truth so
// the level sizes are realistic). Each stage's wall ms side by side, per level the voxels in, kept, and
// the U-Net's GFLOP/s, beside the Eigen gather-GEMM-scatter peer (tools/bench/sparse_conv_peer) running
// the same convolutions on the same maps.
#include <Eigen/Geometry>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <random>

#include "engine/ops/sparse_voxels.h"
#include "engine/util/error.h"
#include "engine/vk/recorder.h"
#include "host/pipeline/pipeline.h"
#include "host/pipeline/synth_fragment.h"
#include "tools/bench/bench_util.h"
#include "tools/bench/commands/bench_subcommands.h"
#include "tools/bench/sparse_conv_peer.h"

namespace uniplane::bench {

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

// Random feature maps of the backbone's three shapes (V, H/f, W/f, C) at f = 16, 8, 4.
std::vector<Tensor> random_maps(vk::Context& ctx, const backbone::MnasFpnConfig& bc, int64_t views) {
  const auto d = bc.depths();
  const int64_t ch[3] = {d[4], d[3], d[2]}, f[3] = {16, 8, 4};
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Tensor> maps;
  for (int l = 0; l < 3; ++l) {
    std::vector<float> v(size_t(views * (bc.height / f[l]) * (bc.width / f[l]) * ch[l]));
    for (float& x : v) x = u(rng);
    maps.push_back(Tensor::from(ctx, {views, bc.height / f[l], bc.width / f[l], ch[l]}, v, "random_map"));
  }
  return maps;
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
  pipeline::PipelineConfig config;
  config.backbone = backbone::MnasFpnConfig::preset(o.backbone_config);
  config.volume = volume_net::load_sparse_unet_config(o.unet_config);
  if (o.unet_config == "paper" || o.unet_config == "tiny")  // presets: inputs follow the backbone
    config.volume.input_channels = pipeline::level_input_channels(config.backbone, config.volume);
  config.decoder.embedding_channels = config.volume.embedding_channels;
  config.validate("bench fragment-forward");
  const backbone::MnasFpnConfig& bc = config.backbone;
  pipeline::SynthFragmentOptions so;
  so.scene_seed = o.scene_seed;
  so.views = o.views;
  so.frame_step = o.frame_step;
  so.width = int(bc.width);
  so.height = int(bc.height);
  if (!o.oracle) so.occupancy_strides.clear();
  const pipeline::FragmentInputs in = pipeline::synth_fragment(ctx, so).inputs;
  const ops::FragmentGrid& grid = in.grid;
  pipeline::PipelineModel model(config);
  model.materialize(ctx, 1);
  std::vector<volume_net::LevelImages> fixed_images;  // --random-maps: the level images of random maps
  if (o.random_maps) {
    const auto maps = random_maps(ctx, bc, o.views);
    fixed_images = pipeline::level_images(in, maps[0], maps[1], maps[2]);
  }

  out << "bench fragment-forward: scene seed " << o.scene_seed << ", " << o.views << " views at " << bc.width
      << "x" << bc.height << ", fragment " << grid.dims[0] << "^3 at " << grid.voxel_size * 100
      << " cm, U-Net " << config.volume.to_json().dump() << " (" << model.volume().arena().numel()
      << " parameters with the backbone), "
      << (o.random_maps ? "random feature maps" : o.backbone_config + " backbone maps") << ", pruning by "
      << (o.oracle ? "the TSDF occupancy ground truth (--oracle)" : "the network's logits")
      << "; wall ms, median of " << o.repeats << " after a warm-up, on " << ctx.caps().name << "\n";

  std::vector<LevelFigures> figs(3);
  std::vector<double> totals, backbone_ms, decoder_ms;
  int64_t keys = 0;
  std::vector<ops::SparseVoxels> last_sets(3);
  for (int rep = 0; rep <= o.repeats; ++rep) {
    pipeline::StageTimings t;
    pipeline::RunOptions ro;
    ro.mode = pipeline::PipelineMode::eval;
    ro.keep_by_truth = o.oracle;
    ro.timings = &t;
    ro.count_flops = rep == 0;
    const auto t0 = Clock::now();
    pipeline::FragmentOutputs y;
    if (o.random_maps) {
      y = pipeline::run_volume(ctx, model, in, fixed_images, ro);
      const auto td = Clock::now();
      pipeline::run_decoder(ctx, model, in, ro.seed, y);
      t.decoder_ms = ms_since(td);
    } else {
      y = pipeline::run_fragment(ctx, model, in, ro);
    }
    const double total = ms_since(t0);
    keys = int64_t(y.key_rows.size());
    const auto& levels = y.levels;
    if (rep == 0) {  // the warm-up builds the pipelines
      for (size_t l = 0; l < 3; ++l) {
        figs[l].voxels = levels[l].voxels.size();
        figs[l].kept = levels[l].kept.level.size();
        figs[l].unet_flops = t.levels[l].unet_flops;
        figs[l].heads_flops = t.levels[l].heads_flops;
        if (!o.no_peer && levels[l].voxels.size() > 0)
          last_sets[l] = ops::sort_unique(ctx, levels[l].voxels.coords, levels[l].voxels.stride).set;
      }
      continue;
    }
    totals.push_back(total);
    backbone_ms.push_back(t.backbone_ms);
    decoder_ms.push_back(t.decoder_ms);
    for (size_t l = 0; l < 3; ++l) {
      figs[l].input_ms.push_back(t.level_input_ms[l]);
      figs[l].maps_ms.push_back(t.levels[l].maps_ms);
      figs[l].unet_ms.push_back(t.levels[l].unet_ms);
      figs[l].heads_ms.push_back(t.levels[l].heads_ms);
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
      f.peer_ms = last_sets[l].size() > 0
                      ? peer_unet_ms(ctx, model.volume().unet(l), last_sets[l], grid, o.peer_threads)
                      : 0;
      peer_total += f.peer_ms;
      out << bench::fmt("%16.1f", f.peer_ms) << bench::fmt("%18.2f", unet_ms > 0 ? f.peer_ms / unet_ms : 0);
    }
    out << "\n";
  }
  double input_total = 0, maps_total = 0, heads_total = 0;
  for (const LevelFigures& f : figs) {
    input_total += bench::median(f.input_ms);
    maps_total += bench::median(f.maps_ms);
    heads_total += bench::median(f.heads_ms);
  }
  const double bb = o.random_maps ? 0 : bench::median(backbone_ms);
  out << "stages (ms): backbone " << (o.random_maps ? std::string("skipped") : bench::fmt("%.1f", bb))
      << " | level inputs " << bench::fmt("%.1f", input_total) << " | maps " << bench::fmt("%.1f", maps_total)
      << " | U-Net " << bench::fmt("%.1f", unet_total) << " | heads " << bench::fmt("%.1f", heads_total)
      << " | decoder " << bench::fmt("%.1f", bench::median(decoder_ms)) << " (" << keys << " keys, "
      << model.config().decoder.queries << " queries)"
      << " | total per fragment " << bench::fmt("%.1f", bench::median(totals))
      << (o.random_maps ? std::string(" (no backbone)\n")
                        : " (backbone for " + std::to_string(o.views) + " views included)\n");
  if (!o.no_peer)
    out << "Eigen peer (" << o.peer_threads
        << " threads, the same convolutions on the same maps, forward only, "
        << "norms and ReLUs not included): " << bench::fmt("%.1f", peer_total) << " ms beside the U-Net's "
        << bench::fmt("%.1f", unet_total) << " ms\n";
  out << "  FLOPs count the gathered pairs of each map (2 · pairs · Cin · Cout), convolutions only; "
         "input_ms "
         "= split + back-projection + level input (+ the previous level's keep rule)\n";
}

}  // namespace

void add_bench_fragment(CLI::App& bench, RunOptions& g) {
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

}  // namespace uniplane::bench
