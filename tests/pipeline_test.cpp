// The fragment pipeline (host/pipeline) end to end:
//  - on a tiny rendered fragment (3 views at 64x48, the `tiny` preset: MnasNet alpha 0.25 + the tiny
//    U-Net, a 24³ fragment at 16 cm, the tiny decoder) in train mode with a tape, keep by the occupancy
//    ground truth and small seeded caps (so the voxel sets cannot change when a parameter moves), every
//    finest voxel a decoder key and unmasked cross-attention (masks are piecewise constant in the
//    parameters; the decoder's own tests check masked attention): a scalar loss of every output (BCE of
//    each level's occupancy logits, MSE of the finest heads and embeddings, of every decoder prediction's
//    class and mask logits and of the output queries) gives a non-zero gradient to at least one
//    parameter of every module (the backbone, each U-Net level, each occupancy head, the normal / offset
//    / centre heads, the embedding, each decoder layer and head), and for a sample of parameters
//    (the largest-gradient element of the largest-gradient tensors of each module) the gradient matches
//    central differences of the forward without tape. h = 1e-4: the network is piecewise smooth (ReLUs),
//    and a backbone weight moves every pixel of its channel, so a larger h crosses many kinks (at h = 1e-2
//    the backbone's differences are 10-30 % off, and with the decoder's terms in the loss one backbone
//    sample is 3.3 % off at 3e-4); the float loss's rounding then gives the tolerance
//    3e-2 |g| + 5e-4 · loss;
//  - the first fragment of the real 7-Scenes sample through the eval forward at 64x48 without error;
//  - train mode keeping by the network's own logits: at most caps[l] voxels kept per level, the same
//    subset for the same seed, another for another seed; eval mode applies no cap;
//  - the model's safetensors round trip (every parameter and buffer, names under backbone2d. and
//    fragment_net. and plane_decoder.) and the config's input-channel and embedding-width rules.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>

#include "engine/nn/checkpoint.h"
#include "engine/nn/functional_losses.h"
#include "engine/vk/recorder.h"
#include "host/pipeline/pipeline.h"
#include "host/pipeline/synth_fragment.h"
#include "tests/reference/losses.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_device.h"
#include "tests/support/tiny_training.h"

namespace uniplane {
namespace {

class Pipeline : public test::VkTest {};

// The module a parameter belongs to, for the "every module gets a gradient" check.
std::string module_of(const std::string& name) {
  if (name.rfind("backbone2d.", 0) == 0) return "backbone2d";
  for (const char* prefix : {"fragment_net.sp_convs.", "fragment_net.occ_preds."})
    if (name.rfind(prefix, 0) == 0) {
      const size_t n = std::string(prefix).size();
      return name.substr(0, name.find('.', n));
    }
  if (name.rfind("plane_decoder.transformer_", 0) == 0) {  // per layer: "...layers.<l>"
    const size_t layers = name.find('.', std::string("plane_decoder.").size());
    return name.substr(0, name.find('.', layers + 1));
  }
  const std::string top = name.substr(0, name.find('.'));
  return name.substr(0, name.find('.', top.size() + 1));
}

struct Targets {
  std::vector<Tensor> occupancy;  // per level, (N) 0/1
  Tensor normal, offset, center, embedding;
  std::vector<Tensor> class_logits, mask_logits;  // per decoder prediction
  Tensor queries;
};

Targets make_targets(vk::Context& ctx, const pipeline::FragmentOutputs& y) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1, 1);
  const auto random = [&](const Tensor& like) {
    std::vector<float> v(size_t(like.numel()));
    for (float& x : v) x = u(rng);
    return Tensor::from(ctx, like.shape(), v, "target");
  };
  Targets t;
  for (const auto& level : y.levels) {
    std::vector<float> v(size_t(level.voxels.size()));
    for (float& x : v) x = u(rng) > 0 ? 1.0f : 0.0f;
    t.occupancy.push_back(Tensor::from(ctx, {level.voxels.size()}, v, "occupancy_target"));
  }
  t.normal = random(y.normal);
  t.offset = random(y.offset);
  t.center = random(y.center);
  t.embedding = random(y.embedding);
  for (const auto& p : y.decoder.predictions) {
    t.class_logits.push_back(random(p.class_logits));
    t.mask_logits.push_back(random(p.mask_logits));
  }
  t.queries = random(y.decoder.queries);
  return t;
}

Tensor loss_of(vk::Recorder& rec, nn::Tape* tape, const pipeline::FragmentOutputs& y, const Targets& t) {
  Tensor loss = nn::mse_loss(rec, tape, y.normal, t.normal);
  loss = nn::weighted_sum(rec, tape, loss, 1.0f, nn::mse_loss(rec, tape, y.offset, t.offset), 1.0f);
  loss = nn::weighted_sum(rec, tape, loss, 1.0f, nn::mse_loss(rec, tape, y.center, t.center), 1.0f);
  loss = nn::weighted_sum(rec, tape, loss, 1.0f, nn::mse_loss(rec, tape, y.embedding, t.embedding), 1.0f);
  for (size_t l = 0; l < y.levels.size(); ++l)
    loss = nn::weighted_sum(rec, tape, loss, 1.0f,
                            nn::bce_with_logits_loss(rec, tape, y.levels[l].output.logits, t.occupancy[l]),
                            1.0f);
  for (size_t p = 0; p < y.decoder.predictions.size(); ++p) {
    const auto& pred = y.decoder.predictions[p];
    loss = nn::weighted_sum(rec, tape, loss, 1.0f,
                            nn::mse_loss(rec, tape, pred.class_logits, t.class_logits[p]), 1.0f);
    loss = nn::weighted_sum(rec, tape, loss, 1.0f,
                            nn::mse_loss(rec, tape, pred.mask_logits, t.mask_logits[p]), 1.0f);
  }
  return nn::weighted_sum(rec, tape, loss, 1.0f, nn::mse_loss(rec, tape, y.decoder.queries, t.queries), 1.0f);
}

pipeline::PipelineConfig gradient_check_config() {
  pipeline::PipelineConfig c = pipeline::PipelineConfig::preset("tiny");
  c.decoder.key_threshold = 1e-6;  // every finest voxel is a key, whatever the occupancy logits
  c.decoder.masked_attention = false;
  return c;
}

TEST_F(Pipeline, GradientsReachEveryModuleAndMatchFiniteDifferences) {
  pipeline::SynthFragmentOptions so = pipeline::SynthFragmentOptions::tiny();
  pipeline::FragmentInputs in = pipeline::synth_fragment(ctx(), so).inputs;
  pipeline::PipelineModel model(gradient_check_config());
  model.materialize(ctx(), 7);
  // Two track queries (the tracker's previous embeddings) join the learned ones.
  {
    std::vector<float> tq(size_t(2 * model.config().decoder.hidden));
    for (size_t i = 0; i < tq.size(); ++i) tq[i] = 0.1f * float(int(i % 7) - 3);
    in.track_queries = Tensor::from(ctx(), {2, model.config().decoder.hidden}, tq, "track_queries");
  }
  const pipeline::RunOptions ro = test::teacher_forced_tiny_run();

  nn::Tape tape(ctx());
  tape.track(model.arena());
  const pipeline::FragmentOutputs y = pipeline::run_fragment(ctx(), model, in, ro, &tape);
  for (const auto& level : y.levels) ASSERT_GT(level.kept.level.size(), 0) << "every level must keep voxels";
  ASSERT_GT(y.coords.dim(0), 0);
  ASSERT_EQ(int64_t(y.key_rows.size()), y.coords.dim(0)) << "every finest voxel is a key";
  ASSERT_EQ(y.decoder.predictions.size(), size_t(model.config().decoder.layers + 1));
  ASSERT_EQ(y.decoder.track_count, 2);
  ASSERT_EQ(y.decoder.predictions.back().mask_logits.shape(),
            (Shape{2 + model.config().decoder.queries, y.coords.dim(0)}));
  const Targets targets = make_targets(ctx(), y);
  float loss0 = 0;
  {
    vk::Recorder rec(ctx());
    model.zero_grad(rec);
    const Tensor loss = loss_of(rec, &tape, y, targets);
    tape.backward(rec, loss);
    rec.submit_and_wait();
    loss0 = loss.download<float>()[0];
  }
  ASSERT_TRUE(std::isfinite(loss0));

  // (a) Every module: some parameter with a non-zero gradient; remember the tensors by |g|.
  struct Sample {
    nn::Parameter* p;
    size_t index;
    double grad;
  };
  std::map<std::string, std::vector<Sample>> by_module;
  for (nn::Parameter* p : model.parameters()) {
    const auto g = p->grad.download<float>();
    size_t arg = 0;
    for (size_t i = 0; i < g.size(); ++i)
      if (std::abs(g[i]) > std::abs(g[arg])) arg = i;
    by_module[module_of(p->name)].push_back({p, arg, g.empty() ? 0.0 : double(g[arg])});
  }
  const std::vector<std::string> expected = {"backbone2d",
                                             "fragment_net.sp_convs.0",
                                             "fragment_net.sp_convs.1",
                                             "fragment_net.sp_convs.2",
                                             "fragment_net.occ_preds.0",
                                             "fragment_net.occ_preds.1",
                                             "fragment_net.occ_preds.2",
                                             "fragment_net.normal_pred",
                                             "fragment_net.offset_pred",
                                             "fragment_net.center_pred",
                                             "fragment_net.embedding_pred",
                                             "plane_decoder.query_feat",
                                             "plane_decoder.query_embed",
                                             "plane_decoder.input_proj",
                                             "plane_decoder.transformer_cross_attention_layers.0",
                                             "plane_decoder.transformer_cross_attention_layers.1",
                                             "plane_decoder.transformer_self_attention_layers.0",
                                             "plane_decoder.transformer_self_attention_layers.1",
                                             "plane_decoder.transformer_ffn_layers.0",
                                             "plane_decoder.transformer_ffn_layers.1",
                                             "plane_decoder.decoder_norm",
                                             "plane_decoder.class_embed",
                                             "plane_decoder.mask_embed"};
  EXPECT_EQ(by_module.size(), expected.size());
  std::vector<Sample> sample;
  for (const std::string& m : expected) {
    SCOPED_TRACE(m);
    auto it = by_module.find(m);
    ASSERT_NE(it, by_module.end());
    auto& list = it->second;
    std::sort(list.begin(), list.end(),
              [](const Sample& a, const Sample& b) { return std::abs(a.grad) > std::abs(b.grad); });
    EXPECT_GT(std::abs(list.front().grad), 0.0) << "no gradient reaches " << m;
    const size_t take = (m == "backbone2d" || m.find("sp_convs") != std::string::npos) ? 2 : 1;
    for (size_t i = 0; i < take && i < list.size(); ++i) sample.push_back(list[i]);
  }

  // (b) Central differences of the forward without tape.
  const auto loss_without_tape = [&] {
    model.arena().touch();
    const pipeline::FragmentOutputs z = pipeline::run_fragment(ctx(), model, in, ro);
    vk::Recorder rec(ctx());
    const Tensor loss = loss_of(rec, nullptr, z, targets);
    rec.submit_and_wait();
    return double(loss.download<float>()[0]);
  };
  EXPECT_NEAR(loss_without_tape(), loss0, 1e-5 * std::abs(loss0)) << "the forward must be repeatable";
  const double h = 1e-4;
  for (const Sample& s : sample) {
    SCOPED_TRACE(s.p->name + "[" + std::to_string(s.index) + "]");
    std::vector<float> v = s.p->value.download<float>();
    const double fd = ref::central_difference_in_place(v, h,
                                                       [&] {
                                                         s.p->value.upload(v);
                                                         return loss_without_tape();
                                                       },
                                                       {s.index})[0];
    s.p->value.upload(v);
    EXPECT_NEAR(s.grad, fd, 3e-2 * std::abs(s.grad) + 5e-4 * double(loss0));
  }
}

TEST_F(Pipeline, RealSceneFirstFragmentRunsTheEvalForward) {
  host::FragmentConfig fc;
  fc.volume_voxels = {24, 24, 24};
  fc.voxel_size_m = 0.16;
  fc.keep_partial_tail = true;  // the 50-frame sample has 3 keyframes: one partial fragment
  const pipeline::ScenePlan s =
      pipeline::plan_scene(std::string(UNIPLANE_SHARED_DATA_DIR) + "/7scenes-redkitchen-50", {}, fc);
  ASSERT_FALSE(s.plan.fragments.empty());
  pipeline::PipelineModel model(pipeline::PipelineConfig::preset("tiny"));
  model.materialize(ctx(), 3);
  const auto& bc = model.config().backbone;
  const pipeline::FragmentInputs in = pipeline::scene_fragment_inputs(
      ctx(), s.scene, s.plan.fragments.front(), int(bc.width), int(bc.height));
  EXPECT_EQ(in.images.shape(), (Shape{int64_t(s.plan.fragments.front().frames.size()), 48, 64, 3}));
  // Normalised: an ImageNet-normalised photo has values of both signs, within a few units.
  const auto px = in.images.download<float>();
  EXPECT_LT(*std::min_element(px.begin(), px.end()), 0.0f);
  EXPECT_GT(*std::max_element(px.begin(), px.end()), 0.0f);
  EXPECT_LT(*std::max_element(px.begin(), px.end()), 3.0f);
  const pipeline::FragmentOutputs y = pipeline::run_fragment(ctx(), model, in);
  ASSERT_EQ(y.levels.size(), 3u);
  EXPECT_EQ(y.levels[0].voxels.size(), 6 * 6 * 6);
  const int64_t n = y.levels.back().voxels.size();
  EXPECT_EQ(y.coords.dim(0), n);
  EXPECT_EQ(y.occupancy.shape(), (Shape{n}));
  EXPECT_EQ(y.normal.shape(), (Shape{n, 3}));
  EXPECT_EQ(y.offset.shape(), (Shape{n, 1}));
  EXPECT_EQ(y.center.shape(), (Shape{n, 3}));
  EXPECT_EQ(y.embedding.shape(), (Shape{n, model.config().volume.embedding_channels}));
  for (float v : y.embedding.download<float>()) ASSERT_TRUE(std::isfinite(v));
  // A tape needs train mode; images of the wrong size are refused.
  nn::Tape tape(ctx());
  EXPECT_THROW(pipeline::run_fragment(ctx(), model, in, {}, &tape), Error);
  pipeline::FragmentInputs wrong = in;
  wrong.images = Tensor::empty(ctx(), {1, 48, 64, 3}, DType::f32, "wrong");
  EXPECT_THROW(pipeline::run_fragment(ctx(), model, wrong), Error);
}

TEST_F(Pipeline, TrainModeCapsTheKeepWithASeededSubset) {
  pipeline::SynthFragmentOptions so = pipeline::SynthFragmentOptions::tiny();
  so.occupancy_strides.clear();
  const pipeline::FragmentInputs in = pipeline::synth_fragment(ctx(), so).inputs;
  pipeline::PipelineModel model(pipeline::PipelineConfig::preset("tiny"));
  model.materialize(ctx(), 4);
  // An untrained net's logits often share one sign over a level; a positive occupancy bias makes the
  // keep rule pass every voxel seen by two views, so the caps bind.
  for (int l = 0; l < 3; ++l) {
    nn::Parameter& bias = model.arena().at("fragment_net.occ_preds." + std::to_string(l) + ".bias");
    bias.value.upload(std::vector<float>(size_t(bias.value.numel()), 50.0f));
  }
  model.arena().touch();
  pipeline::RunOptions ro;
  ro.mode = pipeline::PipelineMode::train;
  ro.caps = {20, 40, 60};
  const auto rows = [&](uint64_t seed) {
    ro.seed = seed;
    const pipeline::FragmentOutputs y = pipeline::run_fragment(ctx(), model, in, ro);
    std::vector<std::vector<int32_t>> kept;
    for (size_t l = 0; l < y.levels.size(); ++l) {
      EXPECT_LE(y.levels[l].kept.level.size(), ro.caps[l]);
      kept.push_back(y.levels[l].kept.level.size() > 0 ? y.levels[l].kept.rows.download<int32_t>()
                                                       : std::vector<int32_t>{});
    }
    EXPECT_GT(y.levels[0].kept_by_rule, ro.caps[0]) << "the cap must bind at level 0";
    return kept;
  };
  const auto a = rows(1), b = rows(1), c = rows(2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a[0], c[0]);
  ro.mode = pipeline::PipelineMode::eval;
  const pipeline::FragmentOutputs e = pipeline::run_fragment(ctx(), model, in, ro);
  EXPECT_EQ(e.levels[0].kept.level.size(), e.levels[0].kept_by_rule);
}

TEST_F(Pipeline, CheckpointRoundTripAndConfigRules) {
  const pipeline::PipelineConfig config = pipeline::PipelineConfig::preset("tiny");
  pipeline::PipelineModel a(config), b(config);
  a.materialize(ctx(), 1);
  b.materialize(ctx(), 2);
  const test::TempDir dir("pipeline_checkpoint");
  a.save(dir / "model.safetensors", 17);
  const nn::CheckpointInfo info = b.load(dir / "model.safetensors");
  EXPECT_EQ(info.step, 17);
  EXPECT_EQ(info.config, config.to_json());
  size_t backbone = 0, volume = 0, decoder = 0;
  for (nn::Parameter* p : b.parameters()) {
    SCOPED_TRACE(p->name);
    backbone += p->name.rfind("backbone2d.", 0) == 0;
    volume += p->name.rfind("fragment_net.", 0) == 0;
    decoder += p->name.rfind("plane_decoder.", 0) == 0;
    EXPECT_EQ(p->value.download<float>(), a.arena().at(p->name).value.download<float>());
  }
  EXPECT_GT(backbone, 0u);
  EXPECT_GT(volume, 0u);
  EXPECT_GT(decoder, 0u);
  EXPECT_EQ(backbone + volume + decoder, b.parameters().size());
  // The U-Net's inputs must follow the backbone's channels.
  pipeline::PipelineConfig wrong = config;
  wrong.volume.input_channels[1] += 1;
  EXPECT_THROW(pipeline::PipelineModel{wrong}, Error);
  // The decoder reads the U-Net's embedding ξ: their widths must agree.
  pipeline::PipelineConfig narrow = config;
  narrow.decoder.embedding_channels += 1;
  EXPECT_THROW(pipeline::PipelineModel{narrow}, Error);
  EXPECT_EQ(pipeline::PipelineConfig::from_json(config.to_json(), "round trip").to_json(), config.to_json());
  EXPECT_THROW(pipeline::PipelineConfig::preset("huge"), Error);
  // A preset with changed fragment fields: the preset's every other value, and only the named fields.
  pipeline::PipelineConfig wide = pipeline::PipelineConfig::preset("cpu");
  wide.fragments.volume_voxels = {96, 96, 48};
  const nlohmann::json wide_json = {{"preset", "cpu"}, {"fragments", {{"volume_voxels", {96, 96, 48}}}}};
  EXPECT_EQ(pipeline::PipelineConfig::from_json(wide_json, "wide").to_json(), wide.to_json());
  EXPECT_THROW(pipeline::PipelineConfig::from_json({{"preset", "huge"}}, "bad"), Error);
  EXPECT_THROW(pipeline::PipelineConfig::from_json({{"preset", 3}}, "bad"), Error);
  // The paper preset: PlanarRecon's backbone and U-Net with the paper decoder, one consistent config.
  const pipeline::PipelineConfig paper = pipeline::PipelineConfig::preset("paper");
  EXPECT_EQ(paper.backbone.width, 640);
  EXPECT_EQ(paper.decoder.queries, 100);
  EXPECT_EQ(paper.decoder.embedding_channels, paper.volume.embedding_channels);
  EXPECT_EQ(pipeline::PipelineConfig::load("paper").to_json(), paper.to_json());
}

// The plane code (PlaneDecoderConfig::plane_code): the decoder reads [ξ, code of the heads' predictions];
// a mask loss sends gradient into ξ's head but none into the normal / offset / centre heads (the code is
// detached), and moving the normal head moves the mask logits (the code does reach the decoder). A model
// without the code loads into one with it by name and shape, leaving exactly the widened layers fresh.
TEST_F(Pipeline, PlaneCodeFeedsTheDecoderWithoutGradientIntoTheHeads) {
  pipeline::PipelineConfig config = gradient_check_config();
  config.decoder.plane_code = true;
  pipeline::SynthFragmentOptions so = pipeline::SynthFragmentOptions::tiny();
  const pipeline::FragmentInputs in = pipeline::synth_fragment(ctx(), so).inputs;
  pipeline::PipelineModel model(config);
  model.materialize(ctx(), 7);
  pipeline::RunOptions ro = test::teacher_forced_tiny_run();
  nn::Tape tape(ctx());
  tape.track(model.arena());
  const pipeline::FragmentOutputs y = pipeline::run_fragment(ctx(), model, in, ro, &tape);
  ASSERT_GT(y.coords.dim(0), 0);
  const Tensor& masks = y.decoder.predictions.back().mask_logits;
  {
    std::vector<float> target(size_t(masks.numel()));
    for (size_t i = 0; i < target.size(); ++i) target[i] = float(int(i % 5) - 2);
    vk::Recorder rec(ctx());
    model.zero_grad(rec);
    const Tensor loss = nn::mse_loss(rec, &tape, masks, Tensor::from(ctx(), masks.shape(), target, "target"));
    tape.backward(rec, loss);
    rec.submit_and_wait();
  }
  double embedding_grad = 0, head_grad = 0;
  for (nn::Parameter* p : model.parameters()) {
    double sum = 0;
    for (float g : p->grad.download<float>()) sum += std::abs(double(g));
    if (p->name.rfind("fragment_net.embedding_pred.", 0) == 0) embedding_grad += sum;
    for (const char* head :
         {"fragment_net.normal_pred.", "fragment_net.offset_pred.", "fragment_net.center_pred."})
      if (p->name.rfind(head, 0) == 0) head_grad += sum;
  }
  EXPECT_GT(embedding_grad, 0.0);
  EXPECT_EQ(head_grad, 0.0);

  ro.mode = pipeline::PipelineMode::eval;
  const std::vector<float> before =
      pipeline::run_fragment(ctx(), model, in, ro).decoder.predictions.back().mask_logits.download<float>();
  nn::Parameter* bias = nullptr;
  for (nn::Parameter* p : model.parameters())
    if (p->name.rfind("fragment_net.normal_pred.", 0) == 0 && p->name.find("bias") != std::string::npos)
      bias = p;
  ASSERT_NE(bias, nullptr);
  bias->value.upload(std::vector<float>(size_t(bias->value.numel()), 3.0f));
  model.arena().touch();
  const std::vector<float> after =
      pipeline::run_fragment(ctx(), model, in, ro).decoder.predictions.back().mask_logits.download<float>();
  ASSERT_EQ(before.size(), after.size());
  EXPECT_NE(before, after);

  // Matching load from the same model without the code.
  pipeline::PipelineConfig plain_config = config;
  plain_config.decoder.plane_code = false;
  pipeline::PipelineModel plain(plain_config);
  plain.materialize(ctx(), 3);
  const test::TempDir dir("plane_code_init");
  plain.save(dir / "plain.safetensors", 9);
  EXPECT_THROW(model.load(dir / "plain.safetensors"), Error);
  const nn::MatchingLoad m = nn::load_matching_checkpoint(dir / "plain.safetensors", model.arena());
  EXPECT_EQ(m.info.step, 9);
  ASSERT_FALSE(m.kept.empty());
  for (const std::string& k : m.kept) {
    SCOPED_TRACE(k);
    EXPECT_TRUE(k.rfind("plane_decoder.input_proj.", 0) == 0 ||
                k.rfind("plane_decoder.mask_embed.layers.2.", 0) == 0);
  }
  EXPECT_EQ(m.loaded + m.kept.size(), model.parameters().size() + model.arena().buffers().size());
  EXPECT_EQ(model.arena().at("backbone2d.conv0.0.weight").value.download<float>(),
            plain.arena().at("backbone2d.conv0.0.weight").value.download<float>());
}

}  // namespace
}  // namespace uniplane
