// The MNASNet + FPN backbone (host/backbone/mnasnet_fpn.h): config parsing and depths (torchvision's
// rounding), parameter and buffer names, output shapes for the presets' widths at a tiny input; in train
// mode (batch norms with batch statistics) the forward against the double reference rebuilt from the same
// weights (tests/reference/mnasnet_fpn.h), the running-statistics update against torch's formula, and
// d(loss)/d(parameter) from the tape against central differences of the double reference; in eval mode
// (batch norm folded into the convs) the forward against the reference with running statistics, refolded
// after the statistics change; a checkpoint round trip including the buffers; an optimizer step leaving
// the buffers alone; and the PlanarRecon import (batch norms unfolded).
//
// Tolerances: the forward runs ~30 float convolutions (and norms) deep; |gpu - ref| <= 2e-4 max|ref| +
// 1e-3 |ref| (float accumulation over fan-ins up to 5 5 480; a wrong tap, stride, residual, skip or norm
// statistic is O(max|ref|)). Running statistics: |gpu - ref| <= 1e-5 + 1e-4 |ref| (float sums over up to
// 2 24 40 rows). Gradients: central differences of the double reference with h = 1e-4 (truncation ~1e-8;
// a ReLU kink inside [p - h, p + h] is unlikely at random weights and would show as one outlier), compared
// with |gpu - fd| <= 2e-3 max|fd| + 2e-2 |fd|.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "engine/nn/checkpoint.h"
#include "engine/nn/functional_losses.h"
#include "engine/nn/optimizer.h"
#include "engine/nn/safetensors.h"
#include "engine/nn/safetensors_values.h"
#include "engine/nn/tape.h"
#include "engine/vk/recorder.h"
#include "host/backbone/mnasnet_fpn.h"
#include "host/backbone/planarrecon_import.h"
#include "tests/reference/batch_norm.h"
#include "tests/reference/compare.h"
#include "tests/reference/conv2d.h"
#include "tests/reference/losses.h"
#include "tests/reference/mnasnet_fpn.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using backbone::MnasFpn;
using backbone::MnasFpnConfig;
using test::VkTest;

class MnasFpnTest : public VkTest {};

std::vector<float> random_vector(size_t n, uint32_t seed, float lo = -1, float hi = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// Kaiming weights from the seed; random biases, norm scales and running statistics (the defaults 0 and 1
// would hide a bias or statistic wired to the wrong conv). Touches the arena (direct uploads).
void randomise(MnasFpn& net) {
  uint32_t seed = 100;
  for (nn::Parameter* p : net.parameters())
    if (p->shape.size() == 1) {
      const bool gamma = ends_with(p->name, ".weight");  // a 1-d weight is a norm's scale
      p->value.upload(random_vector(size_t(p->numel()), seed++, gamma ? 0.5f : -0.2f, gamma ? 1.5f : 0.2f));
    }
  for (nn::Buffer* b : net.buffers()) {
    if (ends_with(b->name, "running_mean"))
      b->value.upload(random_vector(size_t(b->numel()), seed++, -0.5f, 0.5f));
    if (ends_with(b->name, "running_var"))
      b->value.upload(random_vector(size_t(b->numel()), seed++, 0.5f, 2.0f));
    if (ends_with(b->name, "num_batches_tracked")) b->value.upload(std::vector<float>{3.0f});
  }
  net.arena().touch();
}

// Parameters and buffers by name.
std::map<std::string, std::vector<double>> download_params(MnasFpn& net) {
  std::map<std::string, std::vector<double>> out;
  for (nn::Parameter* p : net.parameters()) {
    const auto v = p->value.download<float>();
    out[p->name] = std::vector<double>(v.begin(), v.end());
  }
  for (nn::Buffer* b : net.buffers()) {
    const auto v = b->value.download<float>();
    out[b->name] = std::vector<double>(v.begin(), v.end());
  }
  return out;
}

void expect_maps_match(const backbone::FpnOutputs& out, const ref::MnasFpnResult& want, int64_t n) {
  for (const auto& [name, got, ref_map] :
       {std::tuple{"fine", out.fine, want.fine}, std::tuple{"mid", out.mid, want.mid},
        std::tuple{"coarse", out.coarse, want.coarse}}) {
    SCOPED_TRACE(name);
    EXPECT_EQ(got.shape(), (Shape{n, ref_map.h, ref_map.w, ref_map.c}));
    EXPECT_TRUE(ref::all_close(got.download<float>(), ref_map.values, 2e-4 * max_abs(ref_map.values), 1e-3));
  }
}

backbone::FpnOutputs run_forward(vk::Context& ctx, const MnasFpn& net, const Tensor& x) {
  vk::Recorder rec(ctx);
  auto out = net.forward(rec, x);
  rec.submit_and_wait();
  return out;
}

TEST(MnasFpnConfigTest, DepthsFollowTorchvisionRounding) {
  EXPECT_EQ(MnasFpnConfig::paper().depths(), (std::array<int64_t, 5>{32, 16, 24, 40, 80}));
  MnasFpnConfig half;
  half.alpha = 0.5;
  EXPECT_EQ(half.depths(), (std::array<int64_t, 5>{16, 8, 16, 24, 40}));
  MnasFpnConfig quarter;
  quarter.alpha = 0.25;
  EXPECT_EQ(quarter.depths(), (std::array<int64_t, 5>{8, 8, 8, 16, 24}));
}

TEST(MnasFpnConfigTest, ParsesAndRejects) {
  const auto c = MnasFpnConfig::from_json({{"alpha", 0.5}, {"height", 64}, {"width", 96}}, "cfg.json");
  EXPECT_EQ(c.alpha, 0.5);
  EXPECT_EQ(c.height, 64);
  EXPECT_EQ(c.width, 96);
  EXPECT_EQ(MnasFpnConfig::from_json(c.to_json(), "x").to_json(), c.to_json());
  EXPECT_THROW(MnasFpnConfig::from_json({{"height", 50}}, "cfg.json"), Error);  // not a multiple of 16
  EXPECT_THROW(MnasFpnConfig::from_json({{"alpha", -1}}, "cfg.json"), Error);
  EXPECT_THROW(MnasFpnConfig::from_json({{"depth", 3}}, "cfg.json"), Error);  // unknown field
  EXPECT_THROW(MnasFpnConfig::from_json({{"width", "wide"}}, "cfg.json"), Error);
  EXPECT_THROW(MnasFpnConfig::from_json({{"bn_momentum", 1.5}}, "cfg.json"), Error);
  EXPECT_EQ(MnasFpnConfig::from_json({{"bn_momentum", 0.0003}}, "cfg.json").bn_momentum, 0.0003);
  EXPECT_EQ(MnasFpnConfig().bn_momentum, 0.1);
  EXPECT_THROW(MnasFpnConfig::preset("huge"), Error);
  EXPECT_EQ(MnasFpnConfig::preset("paper").width, 640);
  EXPECT_EQ(MnasFpnConfig::preset("small").width, 320);
}

TEST(MnasFpnConfigTest, NamesMirrorPlanarReconAndLayersHaveThePaperSizes) {
  MnasFpn net(MnasFpnConfig::paper());
  std::set<std::string> names;
  for (nn::Parameter* p : net.parameters()) EXPECT_TRUE(names.insert(p->name).second) << p->name;
  for (const char* n : {"conv0.0.weight", "conv0.1.weight", "conv0.1.bias", "conv0.4.bias", "conv0.6.weight",
                        "conv0.8.0.layers.0.weight", "conv0.8.2.layers.7.bias", "conv1.1.layers.3.weight",
                        "conv1.1.layers.4.weight", "conv2.2.layers.6.weight", "inner1.weight", "inner1.bias",
                        "inner2.bias", "out1.weight", "out2.weight", "out3.weight"})
    EXPECT_TRUE(names.count(n)) << n;
  for (const char* n : {"out1.bias", "conv0.0.bias", "conv0.8.2.layers.6.bias"})
    EXPECT_FALSE(names.count(n)) << n;
  EXPECT_EQ(names.size(), 30u * 3 + 4 + 3);  // 30 conv + norm pairs (weight, gamma, beta), the FPN
  std::set<std::string> buffers;
  for (nn::Buffer* b : net.buffers()) {
    EXPECT_TRUE(buffers.insert(b->name).second) << b->name;
    EXPECT_FALSE(names.count(b->name)) << b->name;
  }
  for (const char* n :
       {"conv0.1.running_mean", "conv0.1.running_var", "conv0.1.num_batches_tracked", "conv0.7.running_var",
        "conv0.8.0.layers.1.running_mean", "conv2.2.layers.7.running_var"})
    EXPECT_TRUE(buffers.count(n)) << n;
  EXPECT_EQ(buffers.size(), 30u * 3);
  const auto layers = net.conv_layers();
  ASSERT_EQ(layers.size(), 3u + 27 + 5);
  // conv2's last block runs at 1/16 (30 x 40), out3 at 1/4 (120 x 160) with 24 outputs.
  EXPECT_EQ(layers[29].name, "conv2.2.layers.6");
  EXPECT_EQ(layers[29].bn_name, "conv2.2.layers.7");
  EXPECT_EQ(layers[1].bn_name, "conv0.4");
  EXPECT_EQ(layers.back().bn_name, "");
  EXPECT_EQ(layers.back().conv_bn, nullptr);
  EXPECT_EQ(layers[29].hout, 30);
  EXPECT_EQ(layers[29].wout, 40);
  EXPECT_EQ(layers.back().name, "out3");
  EXPECT_EQ(layers.back().hout, 120);
  EXPECT_EQ(layers.back().unit->cout(), 24);
  // The depthwise 5x5 of conv2's first block: 240 channels, stride 2.
  EXPECT_EQ(layers[22].kind, backbone::ConvKind::depthwise5x5);
  EXPECT_EQ(layers[22].unit->cout(), 240);
  EXPECT_GT(net.forward_flops_per_image(), 1e9);  // ~1.3 GFLOP at 640 x 480 (printed by the bench)
}

TEST_F(MnasFpnTest, OutputShapesAtATinyInput) {
  for (const double alpha : {MnasFpnConfig::paper().alpha, 0.5}) {
    MnasFpnConfig c{alpha, 48, 32};
    MnasFpn net(c);
    net.materialize(ctx(), 1);
    const Tensor x = Tensor::from(ctx(), {2, 48, 32, 3}, random_vector(2 * 48 * 32 * 3, 5), "x");
    for (const bool training : {true, false}) {
      net.train(training);
      const auto out = run_forward(ctx(), net, x);
      const auto d = c.depths();
      EXPECT_EQ(out.fine.shape(), (Shape{2, 12, 8, d[2]}));
      EXPECT_EQ(out.mid.shape(), (Shape{2, 6, 4, d[3]}));
      EXPECT_EQ(out.coarse.shape(), (Shape{2, 3, 2, d[4]}));
    }
    const Tensor wrong = Tensor::empty(ctx(), {2, 32, 48, 3}, DType::f32, "wrong");
    vk::Recorder rec2(ctx());
    EXPECT_THROW(net.forward(rec2, wrong), Error);
  }
}

// Train mode against the batch-statistics reference, the running statistics after that step against
// torch's update (momentum 0.1, unbiased variance), then eval mode (folded) against the running-statistics
// reference, a second training step and eval again (the fold must follow the new statistics), and a
// checkpoint round trip with the buffers.
TEST_F(MnasFpnTest, TrainUsesBatchStatisticsEvalFoldsRunningStatisticsAndCheckpointRoundTrips) {
  const MnasFpnConfig c{1.0, 48, 80};  // the paper's widths; odd-sized 1/16 map (3 x 5)
  const int64_t n = 2;
  MnasFpn net(c);
  net.materialize(ctx(), 7);
  randomise(net);
  const auto xv = random_vector(size_t(n * c.height * c.width * 3), 8);
  const Tensor x = Tensor::from(ctx(), {n, c.height, c.width, 3}, xv, "x");
  const std::vector<double> xd(xv.begin(), xv.end());

  auto before = download_params(net);
  const auto out = run_forward(ctx(), net, x);  // training mode (the default)
  std::map<std::string, ref::BatchStats> stats;
  expect_maps_match(out, ref::mnasnet_fpn(c, before, xd, n, true, &stats), n);
  ASSERT_EQ(stats.size(), 30u);
  const auto after = download_params(net);
  const double m = c.bn_momentum;
  for (const auto& [bn, st] : stats) {
    SCOPED_TRACE(bn);
    std::vector<double> want_mean, want_var;
    for (size_t i = 0; i < st.mean.size(); ++i) {
      want_mean.push_back((1 - m) * before[bn + ".running_mean"][i] + m * st.mean[i]);
      want_var.push_back((1 - m) * before[bn + ".running_var"][i] +
                         m * st.var[i] * double(st.count) / double(st.count - 1));
    }
    const auto& got_mean = after.at(bn + ".running_mean");
    const auto& got_var = after.at(bn + ".running_var");
    EXPECT_TRUE(ref::all_close(std::vector<float>(got_mean.begin(), got_mean.end()), want_mean, 1e-5, 1e-4));
    EXPECT_TRUE(ref::all_close(std::vector<float>(got_var.begin(), got_var.end()), want_var, 1e-5, 1e-4));
    EXPECT_EQ(after.at(bn + ".num_batches_tracked"), std::vector<double>{4.0});
    EXPECT_EQ(after.at(bn + ".weight"), before.at(bn + ".weight"));  // forward alone changes no parameter
  }

  net.eval();
  const auto eval_out = run_forward(ctx(), net, x);
  expect_maps_match(eval_out, ref::mnasnet_fpn(c, after, xd, n), n);
  const auto eval_again = run_forward(ctx(), net, x);  // the cached fold: same values
  EXPECT_EQ(eval_again.fine.download<float>(), eval_out.fine.download<float>());

  // Another training step on a different batch moves the statistics; eval must refold.
  net.train();
  const Tensor x2 = Tensor::from(ctx(), x.shape(), random_vector(size_t(x.numel()), 9, -2, 2), "x2");
  run_forward(ctx(), net, x2);
  net.eval();
  const auto params2 = download_params(net);
  EXPECT_NE(params2.at("conv1.0.layers.4.running_var"), after.at("conv1.0.layers.4.running_var"));
  const auto eval2 = run_forward(ctx(), net, x);
  expect_maps_match(eval2, ref::mnasnet_fpn(c, params2, xd, n), n);

  // Direct uploads need touch() or prepare_inference(): after prepare_inference the fold follows them.
  nn::Buffer& rv = net.arena().buffer("conv0.1.running_var");
  rv.value.upload(random_vector(size_t(rv.numel()), 10, 0.2f, 0.4f));
  {
    vk::Recorder rec(ctx());
    net.prepare_inference(rec);
    rec.submit_and_wait();
  }
  expect_maps_match(run_forward(ctx(), net, x), ref::mnasnet_fpn(c, download_params(net), xd, n), n);

  // Eval mode has no backward: a tape tracking the parameters is refused.
  nn::Tape tape(ctx());
  tape.track(net.arena());
  vk::Recorder rec_tape(ctx());
  EXPECT_THROW(net.forward(rec_tape, x, &tape), Error);

  // Save, load into a differently seeded network: same parameters and buffers, same outputs bit for bit.
  const std::string path = (std::filesystem::temp_directory_path() / "mnasnet_fpn_test.safetensors").string();
  nn::save_checkpoint(path, net.arena(), nullptr, {0, c.to_json()});
  const nn::SafeTensorsFile saved = nn::load_safetensors(path);
  ASSERT_NE(saved.find("conv0.1.running_var"), nullptr);
  EXPECT_EQ(saved.find("conv0.1.num_batches_tracked")->shape, Shape{});
  MnasFpn other(c);
  other.materialize(ctx(), 99);
  other.eval();
  run_forward(ctx(), other, x);  // folds its own initial statistics: the load must invalidate that
  const auto info = nn::load_checkpoint(path, other.arena(), nullptr);
  EXPECT_EQ(MnasFpnConfig::from_json(info.config, path).to_json(), c.to_json());
  EXPECT_EQ(download_params(other), download_params(net));
  const auto out_net = run_forward(ctx(), net, x), out_other = run_forward(ctx(), other, x);
  EXPECT_EQ(out_other.fine.download<float>(), out_net.fine.download<float>());
  EXPECT_EQ(out_other.coarse.download<float>(), out_net.coarse.download<float>());

  // A checkpoint without a buffer is refused, naming it.
  nn::SafeTensorsFile broken = saved;
  broken.tensors.erase(
      std::find_if(broken.tensors.begin(), broken.tensors.end(),
                   [](const nn::SafeTensor& t) { return t.name == "conv1.2.layers.4.running_mean"; }));
  nn::save_safetensors(path, broken);
  try {
    nn::load_checkpoint(path, other.arena(), nullptr);
    ADD_FAILURE() << "a checkpoint without a buffer was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("conv1.2.layers.4.running_mean"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST_F(MnasFpnTest, TapeGradientsMatchCentralDifferences) {
  // Batch statistics over 2 H W rows per norm: 48 at the 4 x 6 coarsest map. (At 32 x 48, 12 rows, the
  // float forward is so ill-conditioned that gradients were off by up to 15 % from converged differences.)
  const MnasFpnConfig c{0.25, 64, 96};
  MnasFpn net(c);
  net.materialize(ctx(), 11);
  randomise(net);
  const int64_t n = 2;
  const auto xv = random_vector(size_t(n * c.height * c.width * 3), 12);
  const Tensor x = Tensor::from(ctx(), {n, c.height, c.width, 3}, xv, "x");

  // Targets: the outputs' shapes, random.
  vk::Recorder probe(ctx());
  const auto shapes = net.forward(probe, x);
  probe.submit_and_wait();
  const auto tf = random_vector(size_t(shapes.fine.numel()), 13),
             tm = random_vector(size_t(shapes.mid.numel()), 14),
             tc = random_vector(size_t(shapes.coarse.numel()), 15);

  nn::Tape tape(ctx());
  tape.track(net.arena());
  vk::Recorder rec(ctx());
  net.zero_grad(rec);
  const auto out = net.forward(rec, x, &tape);
  const Tensor lf = nn::mse_loss(rec, &tape, out.fine, Tensor::from(ctx(), out.fine.shape(), tf, "tf"));
  const Tensor lm = nn::mse_loss(rec, &tape, out.mid, Tensor::from(ctx(), out.mid.shape(), tm, "tm"));
  const Tensor lc = nn::mse_loss(rec, &tape, out.coarse, Tensor::from(ctx(), out.coarse.shape(), tc, "tc"));
  const Tensor loss = nn::weighted_sum(rec, &tape, nn::weighted_sum(rec, &tape, lf, 1, lm, 1), 1, lc, 1);
  tape.backward(rec, loss);
  rec.submit_and_wait();

  auto params = download_params(net);
  const std::vector<double> xd(xv.begin(), xv.end());
  auto mse = [](const ref::FpnMaps& m, const std::vector<float>& t) {
    double s = 0;
    for (size_t i = 0; i < t.size(); ++i) s += (m.values[i] - t[i]) * (m.values[i] - t[i]);
    return s / double(t.size());
  };
  auto ref_loss = [&]() {
    const auto r = ref::mnasnet_fpn(c, params, xd, n, true);
    return mse(r.fine, tf) + mse(r.mid, tm) + mse(r.coarse, tc);
  };
  const double h = 1e-6;
  // A few elements of parameters all along the network: stem, each stack, the FPN's laterals and heads.
  for (const char* name : {"conv0.0.weight", "conv0.1.weight", "conv0.4.bias", "conv0.8.1.layers.3.weight",
                           "conv0.8.1.layers.4.weight", "conv1.0.layers.0.weight", "conv1.2.layers.7.bias",
                           "conv1.2.layers.7.weight", "conv2.1.layers.3.weight", "conv2.2.layers.1.bias",
                           "inner1.bias", "inner2.weight", "out1.weight", "out2.weight", "out3.weight",
                           "conv0.3.weight", "conv0.6.weight", "conv0.7.weight"}) {
    SCOPED_TRACE(name);
    nn::Parameter& p = net.arena().at(name);
    const auto grad = p.grad.download<float>();
    std::vector<size_t> at;
    std::vector<double> got;
    for (size_t i = 0; i < grad.size(); i += std::max<size_t>(1, grad.size() / 4)) {
      at.push_back(i);
      got.push_back(grad[i]);
    }
    const std::vector<double> want = ref::central_difference_in_place(params[name], h, ref_loss, at);
    EXPECT_TRUE(ref::all_close(std::vector<float>(got.begin(), got.end()), want, 2e-3 * max_abs(want), 2e-2));
  }

  // An optimizer step (weight decay and clipping on) changes the parameters, never the buffers.
  const auto buffers_before = net.arena().buffer_values().download<float>();
  const auto values_before = net.arena().values().download<float>();
  nn::AdamWOptions opt;
  opt.weight_decay = 0.1;
  opt.clip.max_norm = 0.01;
  nn::AdamW adamw(net.arena(), opt);
  const uint64_t version = net.arena().version();
  vk::Recorder step(ctx());
  adamw.step(step, 1e-2);
  step.submit_and_wait();
  EXPECT_GT(net.arena().version(), version);
  EXPECT_EQ(net.arena().buffer_values().download<float>(), buffers_before);
  EXPECT_NE(net.arena().values().download<float>(), values_before);
}

// A PlanarRecon-style state dict (OIHW weights, BatchNorm2d after every MNASNet conv, "backbone2d."
// prefix) imported unfolded: every conv weight is the file's transposed, every norm tensor the file's
// bit for bit; the eval-mode network (folded on the GPU) equals the double reference run on the file's
// tensors with running statistics (the forward tolerance).
TEST_F(MnasFpnTest, ImportsPlanarReconWeightsUnfolded) {
  const MnasFpnConfig c{0.25, 32, 48};
  MnasFpn net(c);
  net.materialize(ctx(), 3);
  nn::SafeTensorsFile file;
  std::map<std::string, std::vector<float>> torch;  // what the file holds, by name without the prefix
  uint32_t seed = 500;
  // F32 but for three tensors in other dtypes torch exports: BF16 and F16 (values made exact in them
  // first, so the import must reproduce them bit for bit) and F64.
  auto put = [&](const std::string& name, const Shape& shape, float lo, float hi) {
    std::vector<float>& v = torch[name] = random_vector(size_t(shape_numel(shape)), seed++, lo, hi);
    if (name == "conv0.0.weight") {
      std::vector<uint16_t> bf16(v.size());
      for (size_t i = 0; i < v.size(); ++i) {
        bf16[i] = uint16_t(std::bit_cast<uint32_t>(v[i]) >> 16);
        v[i] = std::bit_cast<float>(uint32_t(bf16[i]) << 16);
      }
      file.add("backbone2d." + name, nn::StoredType::bf16, shape, bf16.data());
    } else if (name == "conv0.1.bias") {
      std::vector<uint16_t> f16(v.size());
      for (size_t i = 0; i < v.size(); ++i) {
        v[i] = std::round(v[i] * 4096.0f) / 4096.0f;  // k 2^-12, |k| <= 2048: a normal half or zero
        int e = 0;
        const float m = std::frexp(std::fabs(v[i]), &e);  // |v| = m 2^e, m in [0.5, 1)
        f16[i] =
            v[i] == 0 ? 0 : uint16_t((v[i] < 0 ? 0x8000 : 0) | ((e + 14) << 10) | int((2 * m - 1) * 1024));
        ASSERT_EQ(nn::f16_bits_to_float(f16[i]), v[i]);
      }
      file.add("backbone2d." + name, nn::StoredType::f16, shape, f16.data());
    } else if (name == "conv0.1.running_mean") {
      const std::vector<double> f64(v.begin(), v.end());
      file.add("backbone2d." + name, nn::StoredType::f64, shape, f64.data());
    } else {
      file.add("backbone2d." + name, DType::f32, shape, v.data());
    }
  };
  const auto layers = net.conv_layers();
  std::map<std::string, std::vector<double>> want_params;  // the module's layout, for the reference
  auto d = [](const std::vector<float>& v) { return std::vector<double>(v.begin(), v.end()); };
  for (const auto& l : layers) {
    const auto& u = *l.unit;
    const int64_t k = u.params().kernel, co = u.cout(), cg = u.cin() / u.params().groups;
    put(l.name + ".weight", {co, cg, k, k}, -0.5f, 0.5f);
    const auto& oihw = torch[l.name + ".weight"];
    std::vector<double> ohwi(oihw.size());
    for (int64_t o = 0; o < co; ++o)
      for (int64_t i = 0; i < cg; ++i)
        for (int64_t y = 0; y < k; ++y)
          for (int64_t x = 0; x < k; ++x)
            ohwi[size_t(((o * k + y) * k + x) * cg + i)] = oihw[size_t(((o * cg + i) * k + y) * k + x)];
    want_params[l.name + ".weight"] = ohwi;
    std::vector<std::string> names;
    if (!l.conv_bn) {
      if (u.bias()) {
        put(l.name + ".bias", {co}, -0.5f, 0.5f);
        names.push_back(l.name + ".bias");
      }
    } else {
      put(l.bn_name + ".weight", {co}, 0.5f, 1.5f);
      put(l.bn_name + ".bias", {co}, -0.5f, 0.5f);
      put(l.bn_name + ".running_mean", {co}, -0.5f, 0.5f);
      put(l.bn_name + ".running_var", {co}, 0.5f, 2.0f);
      for (const char* t : {".weight", ".bias", ".running_mean", ".running_var"})
        names.push_back(l.bn_name + t);
    }
    for (const auto& nm : names) want_params[nm] = d(torch[nm]);
  }
  const int64_t tracked = 1234;  // torch's dtype for the counter
  file.add("backbone2d.conv0.1.num_batches_tracked", nn::StoredType::i64, {}, &tracked);
  const std::string path =
      (std::filesystem::temp_directory_path() / "mnasnet_import_test.safetensors").string();
  nn::save_safetensors(path, file);
  net.eval();
  const Tensor x =
      Tensor::from(ctx(), {1, c.height, c.width, 3}, random_vector(size_t(c.height * c.width * 3), 77), "x");
  run_forward(ctx(), net, x);  // folds the initial parameters: the import must invalidate that
  backbone::import_planarrecon_weights(path, net);
  const auto params = download_params(net);
  for (const auto& [name, want] : want_params) EXPECT_EQ(params.at(name), want) << name;
  EXPECT_EQ(params.at("conv0.1.num_batches_tracked"), std::vector<double>{1234.0});
  EXPECT_EQ(params.at("conv0.4.num_batches_tracked"), std::vector<double>{0.0});
  const auto xv = x.download<float>();
  expect_maps_match(run_forward(ctx(), net, x), ref::mnasnet_fpn(c, want_params, d(xv), 1), 1);

  // A missing and a wrongly shaped tensor are named.
  nn::SafeTensorsFile broken;
  for (const auto& t : file.tensors)
    if (t.name != "backbone2d.conv1.1.layers.4.running_mean") broken.tensors.push_back(t);
  nn::save_safetensors(path, broken);
  try {
    backbone::import_planarrecon_weights(path, net);
    ADD_FAILURE() << "a missing tensor was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("conv1.1.layers.4.running_mean"), std::string::npos) << e.what();
  }
  broken = file;
  for (auto& t : broken.tensors)
    if (t.name == "backbone2d.conv2.0.layers.7.weight") t.shape = {1, t.shape[0]};
  nn::save_safetensors(path, broken);
  try {
    backbone::import_planarrecon_weights(path, net);
    ADD_FAILURE() << "a wrongly shaped tensor was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("conv2.0.layers.7.weight"), std::string::npos) << e.what();
  }
  // A counter F32 cannot hold exactly.
  broken = file;
  const int64_t inexact = (int64_t(1) << 24) + 1;
  broken.add("backbone2d.conv0.4.num_batches_tracked", nn::StoredType::i64, {}, &inexact);
  nn::save_safetensors(path, broken);
  try {
    backbone::import_planarrecon_weights(path, net);
    ADD_FAILURE() << "an inexact counter was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'backbone2d.conv0.4.num_batches_tracked' (I64 scalar): I64 value "
                                         "16777217 at element 0 is not exactly representable in F32"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(download_params(net), params);  // nothing uploaded from a bad file
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace uniplane
