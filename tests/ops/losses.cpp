// The losses (engine/ops/losses.h) and their tape wrappers (engine/nn/functional_losses.h) in the op
// harness: every loss's value against the double reference (tests/reference/losses.h) and its gradient
// through the tape against central differences (h = 1e-6) of that reference, on odd sizes: MSE; BCE with
// logits at logits of +-30 and +-80 (where a naive log(sigmoid) overflows), hard and soft labels, with and
// without pos_weight; softmax cross-entropy over 301 rows (invocations take several) with ignored targets
// (-1, classes, -7), with and without class weights; dice on logits and on probabilities; the cosine
// distance of rows, absolute and signed, over two pass-1 chunks of rows. Targets, labels and weights are
// not differentiated.
//
// Tolerances: the values within 1e-5 relative (f32 sums of a few thousand terms); gradients within
// 1e-6 max|g| + 1e-4 |g| (f32 arithmetic on values of order one). The forwards reduce in chunks whose
// counts follow the input size: the costs are not declared here.
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "engine/nn/functional_losses.h"
#include "engine/nn/rng.h"
#include "engine/ops/losses.h"
#include "tests/ops/families.h"
#include "tests/reference/losses.h"

namespace uniplane::test {

namespace {

// loss: the tape wrapper (with a null tape, the forward alone).
using Loss = std::function<Tensor(vk::Recorder&, nn::Tape*, const std::vector<Tensor>&)>;

OpCase loss_case(std::string name, std::vector<OpInput> inputs, uint64_t seed, Loss loss,
                 std::function<double(const HostInputs&)> reference) {
  OpCase c;
  c.name = std::move(name);
  c.inputs = std::move(inputs);
  c.seed = seed;
  c.forward = [loss](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& x) {
    return std::vector<Tensor>{loss(rec, tape, x)};
  };
  c.reference = [reference](const HostInputs& x) { return std::vector<std::vector<double>>{{reference(x)}}; };
  c.forward_tol = {0, 1e-5};
  c.check_cost = false;
  c.backward_via = OpCase::Backward::tape;
  c.grad_tol = {0, 1e-4, 1e-6};
  return c;
}

std::vector<int32_t> class_targets(uint64_t seed, int64_t rows, int64_t classes) {
  nn::Rng rng(seed, "losses.targets");
  std::vector<int32_t> y(static_cast<size_t>(rows));
  for (int32_t& v : y) v = int32_t(rng.below(uint64_t(classes)));
  y[5] = -1, y[9] = int32_t(classes), y[270] = -7;  // ignored
  return y;
}

std::vector<OpCase> test_cases() {
  std::vector<OpCase> out;
  out.push_back(loss_case(
      "mse_13x29", {{"x", {13, 29}, -2, 2}, {"target", {13, 29}, -1, 1, false}}, 101,
      [](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& x) {
        return nn::mse_loss(rec, tape, x[0], x[1]);
      },
      [](const HostInputs& x) { return ref::mse(x[0], x[1]); }));
  for (const float pw : {1.0f, 3.5f}) {
    OpCase c = loss_case(
        "bce_1001_pos_weight_" + std::to_string(pw).substr(0, 3),
        {{"logits", {1001}, -6, 6}, {"target", {1001}, 0, 1, false}}, 202,
        [pw](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& x) {
          return nn::bce_with_logits_loss(rec, tape, x[0], x[1], {pw});
        },
        [pw](const HostInputs& x) { return ref::bce_with_logits(x[0], x[1], pw); });
    c.prepare = [](std::vector<std::vector<float>>& x) {
      x[0][0] = 30, x[0][1] = -30, x[0][2] = 80, x[0][3] = -80;  // the large losses
      x[1][0] = 0, x[1][1] = 1, x[1][2] = 0, x[1][3] = 1;
      for (size_t i = 4; i < 300; ++i) x[1][i] = x[1][i] < 0.5f ? 0.0f : 1.0f;  // hard labels too
    };
    out.push_back(c);
  }
  const int64_t rows = 301, classes = 11;
  for (const bool weighted : {false, true}) {
    const std::vector<int32_t> y = class_targets(303, rows, classes);
    std::vector<OpInput> in{{"logits", {rows, classes}, -4, 4}};
    if (weighted) in.push_back({"class_weight", {classes}, 0.2, 2.0, false});
    out.push_back(loss_case(
        std::string("softmax_cross_entropy_301x11") + (weighted ? "_weighted" : ""), in, 303,
        [y, rows](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& x) {
          const Tensor t = Tensor::from(x[0].context(), {rows}, y, "target");
          const Tensor w = x.size() > 1 ? x[1] : Tensor();
          return nn::softmax_cross_entropy_loss(rec, tape, x[0], t, w);
        },
        [y, classes](const HostInputs& x) {
          return ref::softmax_cross_entropy(x[0], y, classes, x.size() > 1 ? x[1] : std::vector<double>{});
        }));
  }
  for (const bool logits : {true, false}) {
    const ops::DiceOptions o{logits, 1.0f};
    out.push_back(loss_case(
        std::string("dice_5x301_") + (logits ? "logits" : "probabilities"),
        {{"x", {5, 301}, logits ? -3.0 : 0.0, logits ? 3.0 : 1.0}, {"target", {5, 301}, 0, 1, false}}, 404,
        [o](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& x) {
          return nn::dice_loss(rec, tape, x[0], x[1], o);
        },
        [logits](const HostInputs& x) { return ref::dice(x[0], x[1], 5, logits, 1.0); }));
  }
  uint64_t seed = 606;
  for (const auto& [r, cols] : {std::pair<int64_t, int64_t>{1037, 3}, {7, 5}})
    for (const bool absolute : {true, false}) {
      const ops::CosineOptions o{absolute, 1e-6f};
      out.push_back(loss_case(
          "cosine_distance_" + shape_string({r, cols}) + (absolute ? "_absolute" : "_signed"),
          {{"x", {r, cols}, -2, 2}, {"target", {r, cols}, -1, 1, false}}, seed++,
          [o](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& x) {
            return nn::cosine_distance_loss(rec, tape, x[0], x[1], o);
          },
          [r = r, absolute](const HostInputs& x) {
            return ref::cosine_distance(x[0], x[1], r, absolute, 1e-6);
          }));
    }
  return out;
}

}  // namespace

OpFamily losses_family() {
  return {"losses", test_cases, [] { return std::vector<OpCase>{}; }};  // no bench rows
}

}  // namespace uniplane::test
