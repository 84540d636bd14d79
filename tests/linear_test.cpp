// The linear layer (engine/ops/linear, shaders/linear/bias_act_backward) and the tape (engine/nn/tape,
// functional, layers): the epilogue backward against the double reference on odd shapes, and the tape's
// gradients for a whole small network (every parameter and the input) against central finite
// differences of the double reference network. The forward on odd shapes and one layer's gradients
// through the tape wrapper are op-harness cases (tests/ops/linear.cpp).
//
// Tolerances: forward 1e-5 + 1e-5 |y| (f32 dot products of <= 19 terms); backward and tape gradients
// 1e-5 * max|g| + 1e-4 |g|. The finite differences use h = 1e-6 on the double network; inputs are drawn
// so that no ReLU input lies within 1e-4 of its kink (checked; a step of h moves it by <= ~1e-5).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/nn/functional_elementwise.h"
#include "engine/nn/functional_linear.h"
#include "engine/nn/functional_losses.h"
#include "engine/nn/layers.h"
#include "engine/nn/rng.h"
#include "engine/ops/basic.h"
#include "engine/ops/linear.h"
#include "tests/reference/compare.h"
#include "tests/reference/linear.h"
#include "tests/reference/losses.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using ops::Activation;

using test::max_abs;
using test::random_floats;
using test::widen;

class Linear : public test::VkTest {};

// dz = dy * act'(z) from y, and the column sums; every activation, overwrite and accumulate; one row
// chunk and several (256 rows each, summed by a second pass), 4-column (cols % 4 == 0) and 1-column
// invocations.
TEST_F(Linear, BiasActBackwardMatchesReference) {
  nn::Rng rng(2);
  for (auto [rows, cols] : {std::pair<int64_t, int64_t>{41, 67}, {601, 64}, {523, 13}, {257, 1}}) {
    for (Activation act :
         {Activation::none, Activation::relu, Activation::relu6, Activation::sigmoid, Activation::tanh}) {
      for (bool accumulate : {false, true}) {
        SCOPED_TRACE(std::to_string(rows) + "x" + std::to_string(cols) + " " + ops::activation_name(act) +
                     (accumulate ? " accumulate" : " overwrite"));
        auto zv = random_floats(rng, size_t(rows * cols), -8, 8);
        std::vector<float> yv(zv.size());
        for (size_t i = 0; i < zv.size(); ++i) yv[i] = float(ref::activation(zv[i], act));
        const auto dyv = random_floats(rng, zv.size(), -1, 1);
        std::vector<double> dz(zv.size()), db(size_t(cols), accumulate ? 0.5 : 0.0);
        for (size_t i = 0; i < zv.size(); ++i) {
          const double z = zv[i], h = 1e-6;
          const double d = (ref::activation(z + h, act) - ref::activation(z - h, act)) / (2 * h);
          // At the kinks (|z| or |z - 6| < h) the difference is 1/2; the shader takes the subgradient 0.
          const bool kink = (act == Activation::relu || act == Activation::relu6) &&
                            (std::abs(z) < 1e-5 || std::abs(z - 6) < 1e-5);
          dz[i] = dyv[i] * (kink ? 0.0 : d);
          db[i % size_t(cols)] += dz[i];
        }
        const Tensor y = Tensor::from(ctx(), {rows, cols}, yv, "y");
        const Tensor dy = Tensor::from(ctx(), {rows, cols}, dyv, "dy");
        const Tensor dzt = Tensor::empty(ctx(), {rows, cols});
        const Tensor dbt =
            Tensor::from(ctx(), {cols}, std::vector<float>(size_t(cols), accumulate ? 0.5f : 7.0f));
        vk::Recorder rec(ctx());
        ops::bias_act_backward(rec, act, y, dy, dzt, {dbt, accumulate});
        rec.submit_and_wait();
        // sigmoid/tanh' from the f32 output: relative error ~ 1e-7 / (1 - y) near saturation.
        EXPECT_TRUE(ref::all_close(dzt.download<float>(), dz, 1e-5, 1e-4));
        EXPECT_TRUE(ref::all_close(dbt.download<float>(), db, 1e-6 * double(rows), 1e-4));
      }
    }
  }
}

// A 3-layer network with ReLU and tanh, MSE loss, gradients of every parameter and of the input through
// the tape, against central differences of the double network.
class TinyNet : public nn::Module {
 public:
  TinyNet() {
    fc0 = &add_module<nn::Linear>("fc0", 3, 7, Activation::relu);
    fc1 = &add_module<nn::Linear>("fc1", 7, 5, Activation::tanh);
    fc2 = &add_module<nn::Linear>("fc2", 5, 2, Activation::none);
  }
  Tensor forward(vk::Recorder& rec, const Tensor& x, nn::Tape* tape) const {
    return fc2->forward(rec, fc1->forward(rec, fc0->forward(rec, x, tape), tape), tape);
  }
  nn::Linear *fc0, *fc1, *fc2;
};

std::vector<ref::MlpLayer> reference_layers(const std::vector<nn::Linear*>& layers) {
  std::vector<ref::MlpLayer> out;
  for (const nn::Linear* l : layers)
    out.push_back({widen(l->weight().value.download<float>()), widen(l->bias()->value.download<float>()),
                   l->in_features(), l->out_features(), l->activation()});
  return out;
}

TEST_F(Linear, TapeGradientsMatchFiniteDifferences) {
  TinyNet net;
  nn::ParameterArena& arena = net.materialize(ctx(), 7);
  // Non-zero biases so their gradients are exercised away from the init.
  nn::Rng rng(3);
  for (nn::Linear* l : {net.fc0, net.fc1, net.fc2}) {
    Tensor b = l->bias()->value;
    b.upload(random_floats(rng, size_t(l->out_features()), -0.3, 0.3));
  }
  const int64_t rows = 9;
  const auto xv = random_floats(rng, size_t(rows * 3), -1, 1),
             tv = random_floats(rng, size_t(rows * 2), -1, 1);
  const Tensor x = Tensor::from(ctx(), {rows, 3}, xv, "x"), t = Tensor::from(ctx(), {rows, 2}, tv, "t");

  nn::Tape tape(ctx());
  tape.track(arena);
  tape.track(x);
  vk::Recorder rec(ctx());
  net.zero_grad(rec);
  const Tensor loss = nn::mse_loss(rec, &tape, net.forward(rec, x, &tape), t);
  EXPECT_EQ(tape.op_names(),
            (std::vector<std::string>{"linear fc0.weight", "linear fc1.weight", "linear fc2.weight", "mse"}));
  tape.backward(rec, loss);
  rec.submit_and_wait();

  std::vector<ref::MlpLayer> layers = reference_layers({net.fc0, net.fc1, net.fc2});
  const std::vector<double> xd = widen(xv), td = widen(tv);
  // No ReLU input near its kink.
  const auto z0 = ref::linear(xd, rows, layers[0].w, layers[0].b, 3, 7, Activation::none);
  for (double z : z0) ASSERT_GT(std::abs(z), 1e-4) << "move the seed: a ReLU input sits on the kink";
  const auto loss_of = [&](const std::vector<ref::MlpLayer>& ls, const std::vector<double>& xin) {
    return ref::mse(ref::mlp(ls, xin, rows), td);
  };
  EXPECT_NEAR(loss.download<float>()[0], loss_of(layers, xd), 1e-5);

  for (size_t li = 0; li < layers.size(); ++li) {
    const nn::Linear* l = std::vector<nn::Linear*>{net.fc0, net.fc1, net.fc2}[li];
    for (bool is_bias : {false, true}) {
      SCOPED_TRACE("layer " + std::to_string(li) + (is_bias ? " bias" : " weight"));
      std::vector<double>& p = is_bias ? layers[li].b : layers[li].w;
      const auto g = ref::central_difference(p, 1e-6, [&](const std::vector<double>& v) {
        std::vector<ref::MlpLayer> ls = layers;
        (is_bias ? ls[li].b : ls[li].w) = v;
        return loss_of(ls, xd);
      });
      const Tensor& gpu = is_bias ? l->bias()->grad : l->weight().grad;
      ASSERT_GT(max_abs(g), 0.0);
      EXPECT_TRUE(ref::all_close(gpu.download<float>(), g, 1e-5 * max_abs(g), 1e-4));
    }
  }
  const auto gx =
      ref::central_difference(xd, 1e-6, [&](const std::vector<double>& v) { return loss_of(layers, v); });
  ASSERT_NE(tape.find_grad(x), nullptr);
  EXPECT_TRUE(ref::all_close(tape.find_grad(x)->download<float>(), gx, 1e-5 * max_abs(gx), 1e-4));
}

// One output feeding two losses (0.3 MSE + 2 BCE): its gradient is accumulated from both consumers.
TEST_F(Linear, GradientsAccumulateOverTwoConsumers) {
  TinyNet net;
  nn::ParameterArena& arena = net.materialize(ctx(), 17);
  nn::Rng rng(4);
  const int64_t rows = 11;
  const auto xv = random_floats(rng, size_t(rows * 3), -1, 1),
             tv = random_floats(rng, size_t(rows * 2), 0, 1);
  const Tensor x = Tensor::from(ctx(), {rows, 3}, xv, "x"), t = Tensor::from(ctx(), {rows, 2}, tv, "t");
  nn::Tape tape(ctx());
  tape.track(arena);
  vk::Recorder rec(ctx());
  net.zero_grad(rec);
  const Tensor out = net.forward(rec, x, &tape);
  const Tensor loss = nn::weighted_sum(rec, &tape, nn::mse_loss(rec, &tape, out, t), 0.3f,
                                       nn::bce_with_logits_loss(rec, &tape, out, t), 2.0f);
  tape.backward(rec, loss);
  rec.submit_and_wait();
  std::vector<ref::MlpLayer> layers = reference_layers({net.fc0, net.fc1, net.fc2});
  const std::vector<double> xd = widen(xv), td = widen(tv);
  const auto loss_of = [&](const std::vector<ref::MlpLayer>& ls) {
    const auto y = ref::mlp(ls, xd, rows);
    return 0.3 * ref::mse(y, td) + 2.0 * ref::bce_with_logits(y, td, 1.0);
  };
  EXPECT_NEAR(loss.download<float>()[0], loss_of(layers), 1e-5);
  const auto g = ref::central_difference(layers[0].w, 1e-6, [&](const std::vector<double>& v) {
    std::vector<ref::MlpLayer> ls = layers;
    ls[0].w = v;
    return loss_of(ls);
  });
  EXPECT_TRUE(ref::all_close(net.fc0->weight().grad.download<float>(), g, 1e-5 * max_abs(g), 1e-4));
}

// Outside training nothing is recorded: no tape, or eval mode, or inputs that need no gradient.
TEST_F(Linear, NoRecordingOutsideTraining) {
  TinyNet net;
  nn::ParameterArena& arena = net.materialize(ctx(), 8);
  const Tensor x = Tensor::from(ctx(), {4, 3}, std::vector<float>(12, 0.1f), "x");
  nn::Tape tape(ctx());
  vk::Recorder rec(ctx());
  net.forward(rec, x, &tape);  // nothing tracked yet: no input requires grad
  EXPECT_EQ(tape.size(), 0u);
  tape.track(arena);
  net.eval();
  EXPECT_FALSE(net.fc1->training());
  const Tensor y = net.forward(rec, x, &tape);
  EXPECT_EQ(tape.size(), 0u);
  EXPECT_FALSE(tape.requires_grad(y));
  net.train();
  net.forward(rec, x, &tape);
  EXPECT_EQ(tape.size(), 3u);
  rec.submit_and_wait();
}

// A mark runs during backward between the backwards of what was recorded after it and before it, and
// runs although no gradient flows through it; it changes no gradient.
TEST_F(Linear, TapeMarksSplitTheBackwardInRecordedOrder) {
  TinyNet net;
  nn::ParameterArena& arena = net.materialize(ctx(), 11);
  nn::Rng rng(5);
  const int64_t rows = 7;
  const Tensor x = Tensor::from(ctx(), {rows, 3}, random_floats(rng, size_t(rows * 3), -1, 1), "x");
  const Tensor t = Tensor::from(ctx(), {rows, 2}, random_floats(rng, size_t(rows * 2), -1, 1), "t");
  const auto grads = [&](bool marks, std::vector<std::pair<std::string, uint32_t>>* seen) {
    nn::Tape tape(ctx());
    tape.track(arena);
    vk::Recorder rec(ctx());
    net.zero_grad(rec);
    const auto mark = [&](const char* name) {
      if (marks)
        tape.mark(name, [seen, name](vk::Recorder& r) { seen->push_back({name, r.dispatch_count()}); });
    };
    mark("first");
    const Tensor h = net.fc1->forward(rec, net.fc0->forward(rec, x, &tape), &tape);
    mark("middle");
    const Tensor loss = nn::mse_loss(rec, &tape, net.fc2->forward(rec, h, &tape), t);
    mark("last");
    const uint32_t before = rec.dispatch_count();
    tape.backward(rec, loss);
    const uint32_t after = rec.dispatch_count();
    rec.submit_and_wait();
    if (seen) {
      seen->push_back({"before", before});
      seen->push_back({"after", after});
    }
    return arena.grads().download<float>();
  };
  std::vector<std::pair<std::string, uint32_t>> seen;
  const std::vector<float> with = grads(true, &seen), without = grads(false, nullptr);
  EXPECT_EQ(with, without);
  ASSERT_EQ(seen.size(), 5u);
  EXPECT_EQ(seen[0].first, "last");
  EXPECT_EQ(seen[1].first, "middle");
  EXPECT_EQ(seen[2].first, "first");
  const uint32_t before = seen[3].second, after = seen[4].second;
  // No backward recorded after "last" but the seed; fc2 and mse between "last" and "middle"; fc0, fc1
  // between "middle" and "first"; nothing before "first".
  EXPECT_LE(seen[0].second, before + 1);
  EXPECT_GT(seen[1].second, seen[0].second);
  EXPECT_GT(seen[2].second, seen[1].second);
  EXPECT_EQ(seen[2].second, after);
}

}  // namespace
}  // namespace uniplane
