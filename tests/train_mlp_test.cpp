// Proof of the training core on a task with a known answer (tools/bench/mlp_task.h): an MLP of
// GEMM + fused bias + ReLU layers, trained through the tape with AdamW, fits sin(pi x) cos(pi y) on
// [-1, 1]^2. The loss must fall below a stated threshold in a fixed number of steps; the tape's
// gradients for the whole network must match central finite differences of the double-precision
// network; the same seed must give the same loss curve bit for bit; and a run resumed from a checkpoint
// must continue bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "engine/nn/functional_linear.h"
#include "engine/nn/functional_losses.h"
#include "tests/reference/compare.h"
#include "tests/reference/linear.h"
#include "tests/reference/losses.h"
#include "tests/support/test_device.h"
#include "tools/bench/mlp_task.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;

std::vector<double> widen(const std::vector<float>& v) {
  return {v.begin(), v.end()};
}
double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

bool same_bits(const std::vector<bench::StepRecord>& a, const std::vector<bench::StepRecord>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    const float la = float(a[i].loss), lb = float(b[i].loss);
    if (std::memcmp(&la, &lb, 4) != 0 || a[i].step != b[i].step) return false;
  }
  return true;
}

class TrainMlp : public test::VkTest {};

// The known answer: the function's variance on the square is 1/4, so the initial MSE is ~0.25 or more;
// 300 full-batch AdamW steps (peak lr 3e-2, 20 warm-up steps, cosine) take the 2-32-32-1 ReLU MLP from
// 0.75 to 2.5e-3 on lavapipe; the threshold 0.01 leaves a 4x margin.
TEST_F(TrainMlp, LossFallsBelowThreshold) {
  bench::MlpTask task(ctx(), {});
  const double initial = task.loss();
  const std::vector<bench::StepRecord> curve = task.run(task.options().steps);
  const double final_loss = task.loss();
  std::printf("[train_mlp] initial loss %.5f, after %lld steps %.6f, mean step %.2f ms\n", initial,
              (long long)curve.size(), final_loss, [&] {
                double s = 0;
                for (const auto& r : curve) s += r.step_ms;
                return s / double(curve.size());
              }());
  EXPECT_GT(initial, 0.1);
  EXPECT_NEAR(curve.front().loss, initial, 1e-6);  // the first step's loss is the initial one
  EXPECT_LT(final_loss, 0.01);
  for (const auto& r : curve) ASSERT_TRUE(std::isfinite(r.loss) && std::isfinite(r.grad_norm)) << r.step;
}

TEST_F(TrainMlp, TapeGradientsOfTheWholeNetworkMatchFiniteDifferences) {
  bench::MlpTaskOptions o;
  o.samples = 37;
  o.hidden = 9;
  o.steps = 30;
  o.warmup = 2;
  o.seed = 5;
  bench::MlpTask task(ctx(), o);
  task.run(6);  // away from the init (biases non-zero)

  nn::Tape tape(ctx());
  tape.track(task.arena());
  vk::Recorder rec(ctx());
  task.model().zero_grad(rec);
  const Tensor loss =
      nn::mse_loss(rec, &tape, task.model().forward(rec, task.inputs(), &tape), task.targets());
  tape.backward(rec, loss);
  rec.submit_and_wait();

  std::vector<ref::MlpLayer> layers;
  for (const nn::Linear* l : task.model().layers())
    layers.push_back({widen(l->weight().value.download<float>()), widen(l->bias()->value.download<float>()),
                      l->in_features(), l->out_features(), l->activation()});
  const std::vector<double> x = widen(task.host_inputs()), t = widen(task.host_targets());
  // No ReLU input within 1e-5 of its kink (a step of h = 1e-7 moves one by far less).
  std::vector<double> h = x;
  for (size_t i = 0; i + 1 < layers.size(); ++i) {
    for (double z : ref::linear(h, o.samples, layers[i].w, layers[i].b, layers[i].in, layers[i].out,
                                ops::Activation::none))
      ASSERT_GT(std::abs(z), 1e-5) << "a ReLU input sits on its kink: change the seed";
    h = ref::linear(h, o.samples, layers[i].w, layers[i].b, layers[i].in, layers[i].out, layers[i].act);
  }
  const auto loss_of = [&](const std::vector<ref::MlpLayer>& ls) {
    return ref::mse(ref::mlp(ls, x, o.samples), t);
  };
  EXPECT_NEAR(loss.download<float>()[0], loss_of(layers), 1e-6);
  for (size_t li = 0; li < layers.size(); ++li)
    for (bool is_bias : {false, true}) {
      SCOPED_TRACE("layer " + std::to_string(li) + (is_bias ? " bias" : " weight"));
      const auto g = ref::central_difference(is_bias ? layers[li].b : layers[li].w, 1e-7,
                                             [&](const std::vector<double>& v) {
                                               std::vector<ref::MlpLayer> ls = layers;
                                               (is_bias ? ls[li].b : ls[li].w) = v;
                                               return loss_of(ls);
                                             });
      const nn::Linear* l = task.model().layers()[li];
      ASSERT_GT(max_abs(g), 0.0);
      EXPECT_TRUE(ref::all_close((is_bias ? l->bias()->grad : l->weight().grad).download<float>(), g,
                                 1e-5 * max_abs(g), 1e-3));
    }
}

// A second known answer, through softmax cross-entropy: two interleaved spirals (one and a half turns
// each, 300 points, no noise) are separable; a 2-32-32-2 ReLU MLP with AdamW classifies the training
// points with >= 97% accuracy within 400 steps (on lavapipe: 300 / 300, final loss 1.0e-3).
TEST_F(TrainMlp, TwoSpiralsWithSoftmaxCrossEntropy) {
  const int64_t n = 300;
  std::vector<float> xv;
  std::vector<int32_t> yv;
  for (int64_t i = 0; i < n; ++i) {
    const int32_t cls = int32_t(i % 2);
    const double r = 0.1 + 0.9 * double(i / 2) / double(n / 2),
                 a = 3.0 * M_PI * double(i / 2) / double(n / 2);
    const double sgn = cls == 0 ? 1.0 : -1.0;
    xv.push_back(float(sgn * r * std::cos(a)));
    xv.push_back(float(sgn * r * std::sin(a)));
    yv.push_back(cls);
  }
  const Tensor x = Tensor::from(ctx(), {n, 2}, xv, "spiral.x"), y = Tensor::from(ctx(), {n}, yv, "spiral.y");
  nn::Mlp net({2, 32, 32, 2});
  nn::ParameterArena& arena = net.materialize(ctx(), 3);
  nn::AdamWOptions ao;
  ao.clip.max_norm = 5.0;
  nn::AdamW opt(arena, ao);
  nn::LrSchedule sched{nn::LrSchedule::Kind::cosine, 2e-2, 20, 0.1, 0, 0, 400, 1e-4};
  nn::Tape tape(ctx());
  tape.track(arena);
  double last = 0;
  for (int64_t step = 0; step < 400; ++step) {
    vk::Recorder rec(ctx());
    net.zero_grad(rec);
    const Tensor loss = nn::softmax_cross_entropy_loss(rec, &tape, net.forward(rec, x, &tape), y);
    tape.backward(rec, loss);
    opt.step(rec, sched.lr(step));
    rec.submit_and_wait();
    tape.clear();
    if (step == 0) {
      EXPECT_NEAR(loss.download<float>()[0], std::log(2.0), 0.5);
    }
    if (step == 399) last = loss.download<float>()[0];
  }
  vk::Recorder rec(ctx());
  net.eval();
  const Tensor logits = net.forward(rec, x, &tape);
  rec.submit_and_wait();
  EXPECT_EQ(tape.size(), 0u);
  const std::vector<float> l = logits.download<float>();
  int64_t correct = 0;
  for (int64_t i = 0; i < n; ++i)
    correct += (l[size_t(2 * i + 1)] > l[size_t(2 * i)]) == (yv[size_t(i)] == 1);
  std::printf("[two spirals] accuracy %lld / %lld, last loss %.4f\n", (long long)correct, (long long)n, last);
  EXPECT_GE(correct, n * 97 / 100);
  EXPECT_LT(last, 0.2);
}

bench::MlpTaskOptions short_run() {
  bench::MlpTaskOptions o;
  o.samples = 200;
  o.steps = 40;
  o.warmup = 5;
  o.seed = 9;
  return o;
}

TEST_F(TrainMlp, SameSeedGivesTheSameLossCurveBitForBit) {
  bench::MlpTask a(ctx(), short_run()), b(ctx(), short_run());
  const auto ca = a.run(25), cb = b.run(25);
  EXPECT_TRUE(same_bits(ca, cb));
  EXPECT_EQ(a.arena().values().download<float>(), b.arena().values().download<float>());
  EXPECT_LT(ca.back().loss, ca.front().loss);
}

TEST_F(TrainMlp, ResumedRunContinuesBitForBit) {
  const fs::path dir = fs::temp_directory_path() / ("uniplane_resume_" + std::to_string(::getpid()));
  const std::string path = (dir / "ckpt.safetensors").string();
  bench::MlpTask a(ctx(), short_run());
  a.run(12);
  a.save(path);
  const auto tail_a = a.run(12);

  bench::MlpTaskOptions other = short_run();
  bench::MlpTask b(ctx(), other);
  b.load(path);
  EXPECT_EQ(b.step(), 12);
  const auto tail_b = b.run(12);
  EXPECT_TRUE(same_bits(tail_a, tail_b));
  EXPECT_EQ(a.arena().values().download<float>(), b.arena().values().download<float>());

  other.hidden = 31;  // another model: refused with the file and the rule named
  bench::MlpTask c(ctx(), other);
  EXPECT_THROW(c.load(path), Error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uniplane
