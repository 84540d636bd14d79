#include "host/pipeline/pipeline.h"

#include <array>
#include <chrono>
#include <memory>

#include "engine/nn/functional_sparse.h"
#include "engine/util/error.h"
#include "engine/vk/recorder.h"
#include "host/decoder/key_selection.h"
#include "host/decoder/plane_code.h"
#include "host/fragments/backproject_view.h"
#include "host/pipeline/photo_consistency.h"

namespace uniplane::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count() * 1e3;
}

void check_inputs(const PipelineModel& model, const FragmentInputs& in) {
  const auto& bc = model.config().backbone;
  const Shape want{int64_t(in.views.size()), bc.height, bc.width, 3};
  if (in.views.empty() || !in.images.defined() || in.images.shape() != want)
    throw Error("run_fragment: the images must be (V, " + std::to_string(bc.height) + ", " +
                std::to_string(bc.width) + ", 3) for " + std::to_string(in.views.size()) +
                " views (the backbone's input size), got " +
                (in.images.defined() ? shape_string(in.images.shape()) : std::string("none")));
  for (const host::CameraView& v : in.views)
    if (v.width != bc.width || v.height != bc.height)
      throw Error("run_fragment: every view's K must be for the " + std::to_string(bc.width) + "x" +
                  std::to_string(bc.height) + " images, got a " + std::to_string(v.width) + "x" +
                  std::to_string(v.height) + " view");
  for (int a = 0; a < 3; ++a)
    if (in.grid.dims[size_t(a)] <= 0 ||
        in.grid.dims[size_t(a)] % model.config().coarse_to_fine.strides[0] != 0)
      throw Error("run_fragment: the fragment grid's dims must be positive multiples of the coarsest stride");
}

// An (0, cols) tensor for a head of an empty finest level.
Tensor empty_rows(vk::Context& ctx, int64_t cols, const char* name) {
  return Tensor::empty(ctx, {0, cols}, DType::f32, name);
}

}  // namespace

ScenePlan plan_scene(const std::string& dir, const host::SceneReadOptions& read,
                     const host::FragmentConfig& fragments) {
  ScenePlan s;
  s.scene = host::read_scene(dir, read);
  s.plan = host::plan_fragments(host::camera_views(s.scene), fragments);
  return s;
}

std::vector<volume_net::LevelImages> level_images(const FragmentInputs& in, const Tensor& coarse,
                                                  const Tensor& mid, const Tensor& fine) {
  if (in.views.empty()) throw Error("pipeline level_images: the fragment has no views");
  std::vector<volume_net::LevelImages> images;
  const std::pair<const Tensor*, double> maps[3] = {{&coarse, 16.0}, {&mid, 8.0}, {&fine, 4.0}};
  for (const auto& [map, factor] : maps) {
    volume_net::LevelImages li;
    li.features = *map;
    li.image_width = in.views.front().width;
    li.image_height = in.views.front().height;
    for (const host::CameraView& v : in.views)
      li.views.push_back(host::backproject_view(v.K, v.pose, factor));
    images.push_back(std::move(li));
  }
  return images;
}

std::vector<volume_net::LevelImages> backbone_level_images(vk::Recorder& rec, const PipelineModel& model,
                                                           const FragmentInputs& in, nn::Tape* tape) {
  const backbone::FpnOutputs maps = model.backbone().forward(rec, in.images, tape);
  std::vector<volume_net::LevelImages> images = level_images(in, maps.coarse, maps.mid, maps.fine);
  if (model.config().photo_consistency)
    add_photo_consistency(in.images.context(), in, model.config().coarse_to_fine.strides, images);
  return images;
}

FragmentOutputs run_volume(vk::Context& ctx, const PipelineModel& model, const FragmentInputs& in,
                           const std::vector<volume_net::LevelImages>& images, const RunOptions& o,
                           nn::Tape* tape) {
  const volume_net::SparseVoxelNet& net = model.volume();
  std::vector<volume_net::LevelResult> results;
  std::vector<volume_net::LevelNetworkStage> stages;
  volume_net::LevelNetworkOptions lo;
  lo.separate_submissions = o.timings != nullptr;
  lo.count_flops = o.timings != nullptr && o.count_flops;
  lo.stages = &stages;
  lo.results = &results;
  const volume_net::LevelNetwork unet = volume_net::make_level_network(ctx, net, in.grid, lo);

  // The keep rule's logits: the network's, or the occupancy ground truth's.
  std::unique_ptr<volume_net::OracleOccupancy> truth;
  if (o.keep_by_truth) {
    if (in.occupancy.empty()) throw Error("run_fragment: keep_by_truth needs FragmentInputs::occupancy");
    truth = std::make_unique<volume_net::OracleOccupancy>(in.grid, in.occupancy);
  }
  std::vector<double> input_ms;
  auto mark = Clock::now();
  const volume_net::LevelNetwork network = [&](vk::Recorder& rec, nn::Tape* t, size_t level,
                                               const ops::VoxelLevel& v, const Tensor& input) {
    input_ms.push_back(ms_since(mark));
    volume_net::LevelOutput y = unet(rec, t, level, v, input);
    if (truth) y.keep_logits = truth->logits(ctx, v);
    mark = Clock::now();
    return y;
  };

  volume_net::CoarseToFineOptions c2f = model.config().coarse_to_fine;
  c2f.caps = o.mode == PipelineMode::train ? (o.caps.empty() ? volume_net::training_caps() : o.caps)
                                           : std::vector<int64_t>{};
  c2f.seed = o.seed;
  mark = Clock::now();
  FragmentOutputs out;
  out.levels = volume_net::run_coarse_to_fine(ctx, in.grid, images, network, c2f, tape);

  const volume_net::LevelResult& finest = results.back();
  out.coords = out.levels.back().voxels.coords;
  out.features = finest.features;
  out.occupancy = finest.heads.occupancy;
  const int64_t cxi = net.config().embedding_channels;
  out.normal = finest.heads.normal.defined() ? finest.heads.normal : empty_rows(ctx, 3, "normal");
  out.offset = finest.heads.offset.defined() ? finest.heads.offset : empty_rows(ctx, 1, "offset");
  out.center = finest.heads.center.defined() ? finest.heads.center : empty_rows(ctx, 3, "center");
  out.embedding =
      finest.heads.embedding.defined() ? finest.heads.embedding : empty_rows(ctx, cxi, "embedding");
  if (o.timings) {
    o.timings->level_input_ms = input_ms;
    o.timings->levels = stages;
  }
  return out;
}

void run_decoder(vk::Context& ctx, const PipelineModel& model, const FragmentInputs& in, uint64_t seed,
                 FragmentOutputs& out, nn::Tape* tape, double key_threshold) {
  const int64_t n = out.coords.defined() ? out.coords.dim(0) : 0;
  std::vector<float> positions(size_t(n) * 3);
  if (n > 0) {
    const std::vector<int32_t> coords = out.coords.download<int32_t>();
    for (int64_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a)
        positions[size_t(3 * i + a)] =
            float(in.grid.origin[size_t(a)] + coords[size_t(4 * i + a)] * in.grid.voxel_size);
    decoder::PlaneDecoderConfig keys = model.config().decoder;
    if (key_threshold >= 0) keys.key_threshold = key_threshold;
    out.key_rows = decoder::select_key_rows(out.occupancy.download<float>(), keys, seed);
  }
  out.positions = Tensor::from(ctx, {n, 3}, positions, "voxel_positions");
  out.decoder = {};
  if (out.key_rows.empty()) return;  // nothing occupied: no keys, no planes

  decoder::DecoderInputs di;
  di.positions = out.positions;
  di.key_rows = Tensor::from(ctx, {int64_t(out.key_rows.size())}, out.key_rows, "decoder_key_rows");
  std::array<double, 3> centre{};
  for (int a = 0; a < 3; ++a) {
    di.origin[size_t(a)] = float(in.grid.origin[size_t(a)]);
    di.extent[size_t(a)] = float(in.grid.dims[size_t(a)] * in.grid.voxel_size);
    centre[size_t(a)] = in.grid.origin[size_t(a)] + 0.5 * double(di.extent[size_t(a)]);
  }
  di.track_queries = in.track_queries;
  vk::Recorder rec(ctx);
  di.xi = out.embedding;
  if (model.config().decoder.plane_code) {
    // The heads' predictions as constants: the code carries no gradient back into them.
    const std::vector<float> code =
        decoder::plane_code(positions, out.normal.download<float>(), out.offset.download<float>(),
                            out.center.download<float>(), centre);
    const Tensor k = Tensor::from(ctx, {n, decoder::kPlaneCodeChannels}, code, "plane_code");
    di.xi = nn::concat_columns(rec, tape, out.embedding, k);
  }
  out.decoder = model.decoder().forward(rec, tape, di);
  rec.submit_and_wait();
}

FragmentOutputs run_fragment(vk::Context& ctx, PipelineModel& model, const FragmentInputs& in,
                             const RunOptions& o, nn::Tape* tape) {
  check_inputs(model, in);
  if (tape && o.mode != PipelineMode::train)
    throw Error(
        "run_fragment: a tape needs train mode (the eval backbone folds its norms and has no backward)");
  model.train(o.mode == PipelineMode::train);
  const auto t0 = Clock::now();

  // 1. Backbone: the three feature maps of every keyframe, as level images with their cameras.
  std::vector<volume_net::LevelImages> images;
  {
    vk::Recorder rec(ctx);
    images = backbone_level_images(rec, model, in, tape);
    rec.submit_and_wait();
  }
  if (o.timings) o.timings->backbone_ms = ms_since(t0);
  if (o.on_stage_end) o.on_stage_end("backbone");

  // 2. Coarse to fine: back-projection, sparse U-Net and occupancy per level, the keep rule, the
  //    finest level's plane heads and embeddings.
  FragmentOutputs out = run_volume(ctx, model, in, images, o, tape);
  if (o.on_stage_end) o.on_stage_end("coarse_to_fine");

  // 3. Plane decoder: learned and track queries attend to the embeddings of the occupied finest voxels;
  //    class and mask logits per query after every layer.
  const auto t_decoder = Clock::now();
  run_decoder(ctx, model, in, o.seed, out, tape, o.key_threshold);
  if (o.timings) o.timings->decoder_ms = ms_since(t_decoder);
  if (o.on_stage_end) o.on_stage_end("decoder");

  if (o.timings) o.timings->total_ms = ms_since(t0);
  return out;
}

}  // namespace uniplane::pipeline
