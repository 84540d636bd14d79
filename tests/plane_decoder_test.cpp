// The plane decoder (host/decoder/plane_decoder.h) on a tiny odd fragment: hidden 12, 3 heads, 2 layers,
// 5 learned + 2 track queries, FFN 16, C_ξ 8 (so input_proj is in), 43 voxels of which 37 are keys (two mask
// words per query). Checks: every prediction's shape and the parameter names; the forward against the
// double-precision reference (tests/reference/plane_decoder) within 2e-4 · max|y| + 1e-3 |y| (the masks'
// logits at the keys are at least 1e-4 from zero, so float and double agree on every mask bit, and some
// bits are blocked, so the masks matter); the tape's gradients of a loss on the last prediction w.r.t. a
// sample of the parameters of every submodule, ξ and the track queries against central differences of
// the reference (h = 1e-5) within 2e-3 · max|g| + 2e-2 |g|; queries whose masks block every key attend to
// every key (equal to the decoder with masked attention off, and to the unmasked reference); a safetensors
// round trip gives the same outputs; the config presets, JSON round trip and every rejection; key selection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <set>

#include "engine/nn/checkpoint.h"
#include "engine/nn/functional_losses.h"
#include "engine/nn/rng.h"
#include "host/decoder/plane_decoder.h"
#include "host/volume_net/sparse_unet_config.h"
#include "tests/reference/compare.h"
#include "tests/reference/losses.h"
#include "tests/reference/plane_decoder.h"
#include "tests/reference/positional_encoding.h"
#include "tests/support/random_vectors.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using decoder::DecoderInputs;
using decoder::DecoderOutputs;
using decoder::PlaneDecoder;
using decoder::PlaneDecoderConfig;
using test::max_abs;
using test::random_floats;
using test::widen;

class PlaneDecoderTest : public test::VkTest {};

constexpr int64_t kVoxels = 43, kTracks = 2;

PlaneDecoderConfig tiny_config() {
  PlaneDecoderConfig c;
  c.hidden = 12;
  c.heads = 3;  // head width 4: the attention op's multiple
  c.layers = 2;
  c.queries = 5;
  c.ffn = 16;
  c.embedding_channels = 8;
  return c;
}

// Host copies of one fragment's inputs, and their tensors.
struct Fragment {
  std::vector<float> xi, positions, track;
  std::vector<int32_t> key_rows;
  DecoderInputs inputs;
};

Fragment make_fragment(vk::Context& ctx, const PlaneDecoderConfig& c, uint64_t seed,
                       int64_t tracks = kTracks) {
  Fragment f;
  nn::Rng rng(seed);
  f.xi = random_floats(rng, size_t(kVoxels * c.embedding_channels));
  f.positions.resize(size_t(kVoxels * 3));
  for (size_t i = 0; i < f.positions.size(); ++i)
    f.positions[i] =
        float(rng.uniform(0, 1)) * std::array{1.3f, 0.9f, 1.1f}[i % 3] + std::array{0.1f, -0.2f, 0.3f}[i % 3];
  f.track = random_floats(rng, size_t(tracks * c.hidden));
  for (int32_t r = 0; r < kVoxels; ++r)
    if (r % 7 != 3) f.key_rows.push_back(r);  // 37 keys: two mask words per query
  f.inputs.xi = Tensor::from(ctx, {kVoxels, c.embedding_channels}, f.xi, "xi");
  f.inputs.positions = Tensor::from(ctx, {kVoxels, 3}, f.positions, "positions");
  f.inputs.key_rows = Tensor::from(ctx, {int64_t(f.key_rows.size())}, f.key_rows, "key_rows");
  f.inputs.origin = {0.1f, -0.2f, 0.3f};
  f.inputs.extent = {1.3f, 0.9f, 1.1f};
  if (tracks > 0) f.inputs.track_queries = Tensor::from(ctx, {tracks, c.hidden}, f.track, "track");
  return f;
}

// The keys' positional encoding (the op's double reference), zero-padded to the hidden width.
std::vector<double> key_positions(const PlaneDecoderConfig& c, const Fragment& f) {
  std::vector<double> points;
  for (int32_t r : f.key_rows)
    for (int a = 0; a < 3; ++a) points.push_back(f.positions[size_t(3 * r + a)]);
  const int64_t pc = c.position_channels(), nk = int64_t(f.key_rows.size());
  const auto e = ref::sine_encoding_3d(
      points, pc, {f.inputs.origin[0], f.inputs.origin[1], f.inputs.origin[2]},
      {f.inputs.extent[0], f.inputs.extent[1], f.inputs.extent[2]}, c.position_temperature);
  std::vector<double> out(size_t(nk * c.hidden), 0.0);
  for (int64_t k = 0; k < nk; ++k)
    for (int64_t j = 0; j < pc; ++j) out[size_t(k * c.hidden + j)] = e[size_t(k * pc + j)];
  return out;
}

ref::ParamValues download_params(const PlaneDecoder& net) {
  ref::ParamValues p;
  for (const nn::Parameter* q : net.arena().parameters()) p[q->name] = widen(q->value.download<float>());
  return p;
}

ref::PlaneDecoderShapeRef ref_shape(const PlaneDecoderConfig& c) {
  return {c.hidden,   c.heads,           c.layers, c.queries, c.ffn, c.embedding_channels,
          c.norm_eps, c.masked_attention};
}

DecoderOutputs run(vk::Context& ctx, const PlaneDecoder& net, const DecoderInputs& in) {
  vk::Recorder rec(ctx);
  DecoderOutputs out = net.forward(rec, nullptr, in);
  rec.submit_and_wait();
  return out;
}

void expect_outputs_match(const DecoderOutputs& got, const ref::PlaneDecoderRef& want, double atol_scale,
                          double rtol) {
  ASSERT_EQ(got.predictions.size(), want.predictions.size());
  for (size_t i = 0; i < got.predictions.size(); ++i) {
    SCOPED_TRACE("prediction " + std::to_string(i));
    const auto& w = want.predictions[i];
    EXPECT_TRUE(ref::all_close(got.predictions[i].class_logits.download<float>(), w.class_logits,
                               atol_scale * std::max(1.0, max_abs(w.class_logits)), rtol));
    EXPECT_TRUE(ref::all_close(got.predictions[i].mask_logits.download<float>(), w.mask_logits,
                               atol_scale * std::max(1.0, max_abs(w.mask_logits)), rtol));
  }
  EXPECT_TRUE(ref::all_close(got.queries.download<float>(), want.queries,
                             atol_scale * std::max(1.0, max_abs(want.queries)), rtol));
}

TEST_F(PlaneDecoderTest, ShapesAndParameterNames) {
  const PlaneDecoderConfig c = tiny_config();
  PlaneDecoder net(c);
  net.materialize(ctx(), 3);
  const auto& a = net.arena();
  EXPECT_EQ(a.at("query_feat.weight").shape, (Shape{5, 12}));
  EXPECT_EQ(a.at("query_embed.weight").shape, (Shape{5, 12}));
  EXPECT_EQ(a.at("input_proj.weight").shape, (Shape{12, 8}));
  EXPECT_EQ(a.at("transformer_cross_attention_layers.1.multihead_attn.k_proj.weight").shape, (Shape{12, 12}));
  EXPECT_EQ(a.at("transformer_cross_attention_layers.0.norm.bias").shape, (Shape{12}));
  EXPECT_EQ(a.at("transformer_self_attention_layers.1.self_attn.out_proj.bias").shape, (Shape{12}));
  EXPECT_EQ(a.at("transformer_ffn_layers.0.linear1.weight").shape, (Shape{16, 12}));
  EXPECT_EQ(a.at("transformer_ffn_layers.1.linear2.weight").shape, (Shape{12, 16}));
  EXPECT_EQ(a.at("decoder_norm.weight").shape, (Shape{12}));
  EXPECT_EQ(a.at("class_embed.weight").shape, (Shape{2, 12}));
  EXPECT_EQ(a.at("mask_embed.layers.2.weight").shape, (Shape{8, 12}));
  EXPECT_EQ(a.find("transformer_ffn_layers.2.linear1.weight"), nullptr);

  const Fragment f = make_fragment(ctx(), c, 1);
  const DecoderOutputs out = run(ctx(), net, f.inputs);
  ASSERT_EQ(out.predictions.size(), 3u);
  for (const auto& p : out.predictions) {
    EXPECT_EQ(p.class_logits.shape(), (Shape{7, 2}));
    EXPECT_EQ(p.mask_logits.shape(), (Shape{7, kVoxels}));
  }
  EXPECT_EQ(out.queries.shape(), (Shape{7, 12}));
  EXPECT_EQ(out.track_count, 2);
  // Without track queries: only the learned ones. Hidden 16 pads the encoding (12 channels) with zeros.
  PlaneDecoderConfig c16 = c;
  c16.hidden = 16;
  c16.heads = 2;
  PlaneDecoder net16(c16);
  net16.materialize(ctx(), 3);
  const Fragment f16 = make_fragment(ctx(), c16, 1, 0);
  const DecoderOutputs out16 = run(ctx(), net16, f16.inputs);
  EXPECT_EQ(out16.track_count, 0);
  EXPECT_EQ(out16.predictions.back().mask_logits.shape(), (Shape{5, kVoxels}));
  EXPECT_EQ(out16.queries.shape(), (Shape{5, 16}));
  for (float v : out16.predictions.back().mask_logits.download<float>()) ASSERT_TRUE(std::isfinite(v));
  // Bad inputs are refused.
  DecoderInputs bad = f.inputs;
  bad.key_rows = Tensor::from(ctx(), {2, 1}, std::vector<int32_t>{0, 1}, "rows");
  vk::Recorder rec(ctx());
  EXPECT_THROW(net.forward(rec, nullptr, bad), Error);
  bad = f.inputs;
  bad.track_queries = Tensor::from(ctx(), {1, 11}, std::vector<float>(11, 0.0f), "track");
  EXPECT_THROW(net.forward(rec, nullptr, bad), Error);
  bad = f.inputs;
  bad.xi = Tensor::from(ctx(), {kVoxels, 7}, std::vector<float>(size_t(kVoxels * 7), 0.0f), "xi");
  EXPECT_THROW(net.forward(rec, nullptr, bad), Error);
}

TEST_F(PlaneDecoderTest, ForwardMatchesReference) {
  for (const int64_t tracks : {kTracks, int64_t(0)}) {
    SCOPED_TRACE("track queries " + std::to_string(tracks));
    const PlaneDecoderConfig c = tiny_config();
    PlaneDecoder net(c);
    net.materialize(ctx(), 7);
    const Fragment f = make_fragment(ctx(), c, 2, tracks);
    const DecoderOutputs out = run(ctx(), net, f.inputs);
    const ref::PlaneDecoderRef want =
        ref::plane_decoder(ref_shape(c), download_params(net), widen(f.xi), kVoxels, f.key_rows,
                           key_positions(c, f), widen(f.track), tracks);
    EXPECT_GT(want.min_key_logit_margin, 1e-4) << "a mask bit is too close to its threshold to test";
    size_t blocked = 0;
    for (const auto& layer : want.attended) blocked += size_t(std::count(layer.begin(), layer.end(), false));
    EXPECT_GT(blocked, 0u) << "no mask blocks anything: the masked attention is not exercised";
    expect_outputs_match(out, want, 2e-4, 1e-3);
  }
}

TEST_F(PlaneDecoderTest, GradientsMatchFiniteDifferences) {
  const PlaneDecoderConfig c = tiny_config();
  PlaneDecoder net(c);
  net.materialize(ctx(), 11);
  const Fragment f = make_fragment(ctx(), c, 4);
  const int64_t nq = c.queries + kTracks;
  nn::Rng rng(5);
  const auto t_mask = random_floats(rng, size_t(nq * kVoxels)), t_class = random_floats(rng, size_t(nq * 2));
  nn::Tape tape(ctx());
  tape.track(net.arena());
  tape.track(f.inputs.xi);
  tape.track(f.inputs.track_queries);
  vk::Recorder rec(ctx());
  net.zero_grad(rec);
  const DecoderOutputs out = net.forward(rec, &tape, f.inputs);
  const Tensor loss = nn::weighted_sum(rec, &tape,
                                       nn::mse_loss(rec, &tape, out.predictions.back().mask_logits,
                                                    Tensor::from(ctx(), {nq, kVoxels}, t_mask, "t")),
                                       1,
                                       nn::mse_loss(rec, &tape, out.predictions.back().class_logits,
                                                    Tensor::from(ctx(), {nq, 2}, t_class, "t")),
                                       1);
  tape.backward(rec, loss);
  rec.submit_and_wait();

  ref::ParamValues params = download_params(net);
  std::vector<double> xi = widen(f.xi), track = widen(f.track);
  const std::vector<double> pos = key_positions(c, f);
  double margin = 1e300;
  const auto ref_loss = [&] {
    const auto o = ref::plane_decoder(ref_shape(c), params, xi, kVoxels, f.key_rows, pos, track, kTracks);
    margin = std::min(margin, o.min_key_logit_margin);
    return ref::mse(o.predictions.back().mask_logits, widen(t_mask)) +
           ref::mse(o.predictions.back().class_logits, widen(t_class));
  };
  const double l0 = ref_loss();
  EXPECT_NEAR(loss.download<float>()[0], l0, 1e-4 * std::max(1.0, l0));

  const auto check = [&](std::vector<double>& values, const std::vector<float>& got, const std::string& what,
                         int samples) {
    std::mt19937 pick(17);
    std::vector<size_t> at;
    std::vector<float> g;
    for (int s = 0; s < samples; ++s) {
      at.push_back(size_t(pick() % values.size()));
      g.push_back(got[at.back()]);
    }
    const std::vector<double> fd = ref::central_difference_in_place(values, 1e-5, ref_loss, at);
    const double scale = max_abs(fd);
    EXPECT_GT(scale, 0) << what << ": no gradient reached it";
    EXPECT_TRUE(ref::all_close(g, fd, 2e-3 * scale, 2e-2)) << what;
  };
  const Tensor* dxi = tape.find_grad(f.inputs.xi);
  const Tensor* dtrack = tape.find_grad(f.inputs.track_queries);
  ASSERT_NE(dxi, nullptr);
  ASSERT_NE(dtrack, nullptr);
  check(xi, dxi->download<float>(), "xi", 16);
  check(track, dtrack->download<float>(), "track queries", 10);
  for (const char* name : {"query_feat.weight",
                           "query_embed.weight",
                           "input_proj.weight",
                           "input_proj.bias",
                           "transformer_cross_attention_layers.0.multihead_attn.q_proj.weight",
                           "transformer_cross_attention_layers.0.multihead_attn.k_proj.weight",
                           "transformer_cross_attention_layers.1.multihead_attn.v_proj.bias",
                           "transformer_cross_attention_layers.1.multihead_attn.out_proj.weight",
                           "transformer_cross_attention_layers.0.norm.weight",
                           "transformer_self_attention_layers.0.self_attn.q_proj.weight",
                           "transformer_self_attention_layers.1.self_attn.k_proj.weight",
                           "transformer_self_attention_layers.1.self_attn.v_proj.weight",
                           "transformer_self_attention_layers.0.self_attn.out_proj.bias",
                           "transformer_self_attention_layers.1.norm.bias",
                           "transformer_ffn_layers.0.linear1.weight",
                           "transformer_ffn_layers.1.linear1.bias",
                           "transformer_ffn_layers.1.linear2.weight",
                           "transformer_ffn_layers.0.norm.weight",
                           "decoder_norm.weight",
                           "decoder_norm.bias",
                           "class_embed.weight",
                           "class_embed.bias",
                           "mask_embed.layers.0.weight",
                           "mask_embed.layers.1.bias",
                           "mask_embed.layers.2.weight"}) {
    const nn::Parameter& p = net.arena().at(name);
    check(params.at(name), p.grad.download<float>(), name, 6);
  }
  EXPECT_GT(margin, 5e-5) << "a finite-difference step flipped a mask bit";
  tape.clear();
}

// mask_embed's last layer zeroed with a negative bias and ξ positive: every mask logit is negative, so
// every mask blocks every key, and every query must attend to all keys.
TEST_F(PlaneDecoderTest, EmptyMasksAttendToEveryKey) {
  PlaneDecoderConfig c = tiny_config(), unmasked = tiny_config();
  unmasked.masked_attention = false;
  PlaneDecoder net(c), plain(unmasked);
  net.materialize(ctx(), 9);
  plain.materialize(ctx(), 9);  // the same seed: the same values
  for (PlaneDecoder* d : {&net, &plain}) {
    d->arena().at("mask_embed.layers.2.weight").value.upload(std::vector<float>(8 * 12, 0.0f));
    d->arena().at("mask_embed.layers.2.bias").value.upload(std::vector<float>(8, -0.5f));
    d->arena().touch();
  }
  Fragment f = make_fragment(ctx(), c, 6);
  for (float& v : f.xi) v = std::abs(v) + 0.1f;
  f.inputs.xi.upload(f.xi);
  const DecoderOutputs got = run(ctx(), net, f.inputs), want = run(ctx(), plain, f.inputs);
  ASSERT_EQ(got.predictions.size(), want.predictions.size());
  const auto dq = got.queries.download<float>();
  EXPECT_TRUE(ref::all_close(dq, widen(want.queries.download<float>()), 1e-5, 1e-5));
  for (size_t i = 0; i < got.predictions.size(); ++i)
    EXPECT_TRUE(ref::all_close(got.predictions[i].class_logits.download<float>(),
                               widen(want.predictions[i].class_logits.download<float>()), 1e-5, 1e-5))
        << "prediction " << i;
  const ref::PlaneDecoderRef r =
      ref::plane_decoder(ref_shape(unmasked), download_params(plain), widen(f.xi), kVoxels, f.key_rows,
                         key_positions(c, f), widen(f.track), kTracks);
  expect_outputs_match(got, r, 2e-4, 1e-3);
}

TEST_F(PlaneDecoderTest, CheckpointRoundTrip) {
  const PlaneDecoderConfig c = tiny_config();
  PlaneDecoder a(c), b(c);
  a.materialize(ctx(), 21);
  b.materialize(ctx(), 22);
  const Fragment f = make_fragment(ctx(), c, 8);
  const DecoderOutputs before = run(ctx(), a, f.inputs);
  test::TempDir dir("plane_decoder");
  const std::string path = dir / "decoder.safetensors";
  nn::save_checkpoint(path, a.arena(), nullptr, {5, c.to_json()});
  const nn::CheckpointInfo info = nn::load_checkpoint(path, b.arena(), nullptr);
  EXPECT_EQ(info.step, 5);
  EXPECT_EQ(PlaneDecoderConfig::from_json(info.config, "checkpoint").to_json(), c.to_json());
  const DecoderOutputs after = run(ctx(), b, f.inputs);
  for (size_t i = 0; i < before.predictions.size(); ++i) {
    EXPECT_EQ(before.predictions[i].mask_logits.download<float>(),
              after.predictions[i].mask_logits.download<float>());
    EXPECT_EQ(before.predictions[i].class_logits.download<float>(),
              after.predictions[i].class_logits.download<float>());
  }
  EXPECT_EQ(before.queries.download<float>(), after.queries.download<float>());
}

TEST(PlaneDecoderConfigTest, PresetsRoundTripAndRejections) {
  const PlaneDecoderConfig small = PlaneDecoderConfig::preset("small"),
                           paper = PlaneDecoderConfig::preset("paper");
  EXPECT_EQ(small.hidden, 64);
  EXPECT_EQ(small.heads, 4);
  EXPECT_EQ(small.layers, 3);
  EXPECT_EQ(small.queries, 32);
  EXPECT_EQ(small.ffn, 256);
  EXPECT_EQ(small.key_cap, 16384);
  EXPECT_EQ(paper.hidden, 256);
  EXPECT_EQ(paper.heads, 8);
  EXPECT_EQ(paper.layers, 9);
  EXPECT_EQ(paper.queries, 100);
  EXPECT_EQ(paper.ffn, 2048);
  EXPECT_EQ(paper.key_cap, 65536);
  EXPECT_EQ(small.embedding_channels, volume_net::SparseUNetConfig{}.embedding_channels);
  EXPECT_NO_THROW(paper.check_unet(volume_net::SparseUNetConfig::paper(), "t"));
  EXPECT_THROW(paper.check_unet(volume_net::SparseUNetConfig::tiny(), "t"), Error);  // C_xi 4
  EXPECT_DOUBLE_EQ(small.key_threshold, 0.5);
  EXPECT_EQ(paper.position_channels(), 252);
  EXPECT_EQ(PlaneDecoderConfig::from_json(paper.to_json(), "t.json").to_json(), paper.to_json());
  EXPECT_EQ(PlaneDecoderConfig::from_json(nlohmann::json::object(), "t.json").to_json(), small.to_json());
  const PlaneDecoderConfig top = PlaneDecoderConfig::from_json({{"key_cap_rule", "top_occupancy"}}, "t.json");
  EXPECT_EQ(top.key_cap_rule, decoder::KeyCapRule::top_occupancy);
  EXPECT_THROW(PlaneDecoderConfig::preset("large"), Error);
  for (const nlohmann::json& bad :
       {nlohmann::json{{"hidden_dim", 64}}, nlohmann::json{{"heads", 5}}, nlohmann::json{{"heads", 32}},
        nlohmann::json{{"hidden", "64"}}, nlohmann::json{{"layers", 0}},
        nlohmann::json{{"key_threshold", 1.0}}, nlohmann::json{{"key_cap", 0}},
        nlohmann::json{{"key_cap_rule", "first"}}, nlohmann::json{{"masked_attention", 1}},
        nlohmann::json{{"norm_eps", 0}}, nlohmann::json::array()}) {
    SCOPED_TRACE(bad.dump());
    EXPECT_THROW(PlaneDecoderConfig::from_json(bad, "t.json"), Error);
  }
  try {
    PlaneDecoderConfig::from_json({{"colour", 1}}, "t.json");
    FAIL() << "an unknown field was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown plane decoder config field \"colour\""), std::string::npos)
        << e.what();
  }
  test::TempDir dir("plane_decoder_config");
  const std::string broken = dir / "broken.json", good = dir / "good.json";
  std::ofstream(broken) << "{\"hidden\": 64,";
  std::ofstream(good) << R"({"hidden": 24, "heads": 3, "queries": 7})";
  EXPECT_THROW(decoder::load_plane_decoder_config(broken), Error);
  EXPECT_THROW(decoder::load_plane_decoder_config(dir / "missing.json"), Error);
  const PlaneDecoderConfig loaded = decoder::load_plane_decoder_config(good);
  EXPECT_EQ(loaded.hidden, 24);
  EXPECT_EQ(loaded.heads, 3);
  EXPECT_EQ(loaded.queries, 7);
  EXPECT_EQ(loaded.layers, 3);
}

TEST(PlaneDecoderKeys, SelectionThresholdCapAndSeed) {
  PlaneDecoderConfig c = tiny_config();
  c.key_threshold = 0.6;  // logit >= log(1.5) = 0.405
  std::vector<float> logits;
  nn::Rng rng(3);
  for (int i = 0; i < 301; ++i) logits.push_back(float(rng.uniform(-3, 3)));
  logits[10] = 0.40f;  // below
  logits[11] = 0.41f;  // above
  std::vector<int32_t> candidates;
  for (int32_t i = 0; i < 301; ++i)
    if (logits[size_t(i)] >= std::log(1.5)) candidates.push_back(i);
  c.key_cap = 1000;
  EXPECT_EQ(decoder::select_key_rows(logits, c, 1), candidates);
  EXPECT_EQ(std::count(candidates.begin(), candidates.end(), 10), 0);
  EXPECT_EQ(std::count(candidates.begin(), candidates.end(), 11), 1);
  c.key_cap = 40;
  const auto a = decoder::select_key_rows(logits, c, 1), b = decoder::select_key_rows(logits, c, 1),
             other = decoder::select_key_rows(logits, c, 2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, other);
  ASSERT_EQ(a.size(), 40u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::set<int32_t>(a.begin(), a.end()).size(), 40u);
  for (int32_t r : a) EXPECT_TRUE(std::binary_search(candidates.begin(), candidates.end(), r)) << r;
  c.key_cap_rule = decoder::KeyCapRule::top_occupancy;
  const auto top = decoder::select_key_rows(logits, c, 1);
  ASSERT_EQ(top.size(), 40u);
  std::vector<float> sorted = logits;
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  for (int32_t r : top) EXPECT_GE(logits[size_t(r)], sorted[39]) << r;
  logits[5] = NAN;
  EXPECT_THROW(decoder::select_key_rows(logits, c, 1), Error);
}

}  // namespace
}  // namespace uniplane
