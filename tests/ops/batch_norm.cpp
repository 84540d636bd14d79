// Batch norm (engine/ops/batch_norm.h; its tape wrapper nn::batch_norm) in the op harness, plain and with
// the fused activation y = act(bn(x)) (relu, relu6), on odd C (scalar storage-buffer shaders) and C % 4
// == 0 (vec4 shaders on rgba32f texels; the scalar fallback they take for views a texel buffer cannot
// bind is the odd-C shader), rows below, at and across the statistics' 64-row chunks, and one row:
//  - the training forward: y, the stats (mean, rstd), the running mean and (unbiased) variance updated
//    with momentum 0.3, and num_batches_tracked + 1; x in [1, 5] (mean 3, half-range 2) so a one-pass
//    E[x^2] - E[x]^2 variance would lose digits; the eval forward with the running statistics;
//  - gradients of x, gamma and beta through ops::batch_norm_backward and through nn::batch_norm, against
//    central differences (h = 1e-5) of the double forward.
// With an activation, gamma in [2, 3.5] and beta in [0.5, 2.5] put h = bn(x) on both sides of relu's kink
// and of relu6's two; every such case takes the first seed whose h populates each region and keeps 1e-4
// away from the kinks (nearer, the float and double masks, and a difference step, could straddle one).
// Tolerances: y |y - ref| <= 2e-5 (+ 1e-6 |ref| with an activation, |y| up to ~10): a few float
// roundings of normalised values; stats and running statistics 1e-6 + 1e-5 |ref| (the rstd of one row is
// 1 / sqrt(eps): the same relative bound holds); the counter exactly; gradients 1e-5 max|g| + 1e-4 |g|
// (sums over up to 600 rows in float). The costs are not checked: the statistics pass's dispatches follow
// its fixed 64-row chunking.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/nn/functional_batch_norm.h"
#include "engine/ops/batch_norm.h"
#include "tests/ops/families.h"
#include "tests/reference/batch_norm.h"

namespace uniplane::test {

namespace {

using ops::Activation;
using B = OpCase::Backward;

constexpr float kEps = 1e-5f, kMomentum = 0.3f;

double act_ref(double h, Activation a) {
  if (a == Activation::relu) return std::max(h, 0.0);
  if (a == Activation::relu6) return std::clamp(h, 0.0, 6.0);
  return h;
}

// Every region of the activation holds values (h < 0, 0 < h < 6, and h > 6 for relu6) and no h lies
// within 1e-4 of a kink.
bool covers_regions_away_from_kinks(const std::vector<double>& h, Activation a) {
  size_t below = 0, inside = 0, above = 0;
  double nearest = 1e9;
  for (double v : h) {
    below += v < 0;
    inside += v > 0 && v < 6;
    above += v > 6;
    nearest = std::min({nearest, std::abs(v), a == Activation::relu6 ? std::abs(v - 6) : 1e9});
  }
  return below > 0 && inside > 0 && (a != Activation::relu6 || above > 0) && nearest > 1e-4;
}

enum class Mode { train, eval, gradients };

// Inputs x, gamma, beta, then for train the running mean and variance and num_batches_tracked, for eval
// the running mean and variance. Outputs: train y, stats, the updated running mean, variance and counter;
// eval y; gradients y and stats (y alone on the tape).
// Bench cases keep their seed (their h need not avoid the kinks: nothing is differentiated numerically).
OpCase batch_norm_case(const Shape& shape, Activation act, Mode mode, B via, uint64_t seed,
                       bool bench = false) {
  const int64_t c = shape.back(), m = shape_numel(shape) / c;
  const bool with_act = act != Activation::none;
  OpCase k;
  k.name = std::string(mode == Mode::train  ? "train_"
                       : mode == Mode::eval ? "eval_"
                                            : "grad_") +
           shape_string(shape) + (with_act ? std::string("_") + ops::activation_name(act) : "") +
           (via == B::tape ? "_tape" : "");
  k.seed = seed;
  const double x_lo = mode == Mode::eval && !with_act ? -3 : 1,
               x_hi = mode == Mode::eval && !with_act ? 3 : 5;
  k.inputs = {{"x", shape, x_lo, x_hi},
              {"gamma", {c}, with_act ? 2 : 0.5, with_act ? 3.5 : 1.5},
              {"beta", {c}, with_act ? 0.5 : -1, with_act ? 2.5 : 1}};
  if (mode != Mode::gradients) {
    k.inputs.push_back({"running_mean", {c}, -1, 1, false});
    k.inputs.push_back({"running_var", {c}, 0.5, 2, false});
  }
  if (mode == Mode::train) {
    k.inputs.push_back({"num_batches_tracked", {}, 0, 10, false});
    k.prepare = [](std::vector<std::vector<float>>& v) { v[5][0] = std::floor(v[5][0]); };  // a count
  }
  for (int tries = 0; with_act && mode != Mode::eval && !bench; k.seed += 1000) {
    const auto v = draw_inputs(k);
    const HostInputs h{{v[0].begin(), v[0].end()}, {v[1].begin(), v[1].end()}, {v[2].begin(), v[2].end()}};
    if (covers_regions_away_from_kinks(ref::batch_norm_train(h[0], m, c, h[1], h[2], kEps).y, act)) break;
    if (++tries == 100) throw std::logic_error(k.name + ": no seed keeps h away from the kinks");
  }
  const ops::BatchNormParams p{kEps, kMomentum, act};
  k.forward = [mode, p, c](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& in) {
    vk::Context& ctx = in[0].context();
    if (tape) {
      nn::Parameter gamma, beta;
      gamma.value = in[1];
      beta.value = in[2];
      return std::vector<Tensor>{nn::batch_norm(rec, tape, in[0], gamma, beta, Tensor(), Tensor(), p, true)};
    }
    const Tensor y = Tensor::empty(ctx, in[0].shape(), DType::f32, "y");
    if (mode == Mode::eval) {
      ops::batch_norm_forward_eval(rec, in[0], in[1], in[2], in[3], in[4], p, y);
      return std::vector<Tensor>{y};
    }
    const Tensor stats = Tensor::empty(ctx, {2 * c}, DType::f32, "stats");
    if (mode == Mode::gradients) {
      ops::batch_norm_forward_train(rec, in[0], in[1], in[2], Tensor(), Tensor(), p, y, stats);
      return std::vector<Tensor>{y, stats};
    }
    ops::batch_norm_forward_train(rec, in[0], in[1], in[2], in[3], in[4], p, y, stats, in[5]);
    return std::vector<Tensor>{y, stats, in[3], in[4], in[5]};
  };
  k.reference = [mode, act, m, c](const HostInputs& in) {
    if (mode == Mode::eval) {
      auto y = ref::batch_norm_eval(in[0], m, c, in[1], in[2], in[3], in[4], kEps);
      for (double& v : y) v = act_ref(v, act);
      return std::vector<std::vector<double>>{y};
    }
    const ref::BatchNormForward f = ref::batch_norm_train(in[0], m, c, in[1], in[2], kEps);
    std::vector<double> y = f.y, stats = f.mean;
    for (double& v : y) v = act_ref(v, act);
    for (size_t j = 0; j < size_t(c); ++j) stats.push_back(1.0 / std::sqrt(f.var[j] + kEps));
    if (mode == Mode::gradients) return std::vector<std::vector<double>>{y, stats};
    std::vector<double> rm(static_cast<size_t>(c)), rv(static_cast<size_t>(c));
    for (size_t j = 0; j < size_t(c); ++j) {
      const double unbiased = m > 1 ? f.var[j] * double(m) / double(m - 1) : f.var[j];
      rm[j] = (1 - kMomentum) * in[3][j] + kMomentum * f.mean[j];
      rv[j] = (1 - kMomentum) * in[4][j] + kMomentum * unbiased;
    }
    return std::vector<std::vector<double>>{y, stats, rm, rv, {in[5][0] + 1}};
  };
  k.forward_tol = {2e-5, with_act ? 1e-6 : 0};
  k.output_tol = {{1e-6, 1e-5}, {1e-6, 1e-5}, {1e-6, 1e-5}, {0, 0}};
  k.check_cost = false;
  if (mode != Mode::gradients) return k;
  k.backward_via = via;
  k.backward = [act, c](vk::Recorder& rec, const std::vector<Tensor>& x, const std::vector<Tensor>& y,
                        const Tensor& dy) {
    vk::Context& ctx = x[0].context();
    const std::vector<Tensor> dx{Tensor::empty(ctx, x[0].shape(), DType::f32, "dx"),
                                 Tensor::empty(ctx, {c}, DType::f32, "dgamma"),
                                 Tensor::empty(ctx, {c}, DType::f32, "dbeta")};
    ops::batch_norm_backward(rec, x[0], x[1], x[2], y[1], dy, act,
                             {{dx[0], false}, {dx[1], false}, {dx[2], false}});
    return dx;
  };
  k.fd_step = 1e-5;
  k.grad_tol = {0, 1e-4, 1e-5};
  return k;
}

std::vector<OpCase> test_cases() {
  std::vector<OpCase> out;
  uint64_t seed = 1;
  for (const Shape& s : {Shape{2, 5, 7, 3}, Shape{1, 256, 5}, Shape{3, 9, 11, 13}, Shape{1, 1, 600, 1},
                         Shape{1, 1}, Shape{3, 9, 11, 8}, Shape{1, 2, 300, 4}, Shape{1, 3, 12}})
    out.push_back(batch_norm_case(s, Activation::none, Mode::train, B::none, seed++));
  out.push_back(batch_norm_case({2, 3, 5, 7}, Activation::none, Mode::eval, B::none, seed++));
  for (const Shape& s :
       {Shape{2, 5, 7, 3}, Shape{3, 9, 11, 13}, Shape{1, 1, 600, 1}, Shape{3, 9, 11, 8}, Shape{1, 2, 300, 4}})
    out.push_back(batch_norm_case(s, Activation::none, Mode::gradients, B::explicit_op, seed++));
  out.push_back(batch_norm_case({2, 5, 3, 6}, Activation::none, Mode::gradients, B::tape, seed++));
  for (const Shape& s : {Shape{2, 5, 7, 3}, Shape{1, 3, 100, 8}, Shape{3, 9, 11, 13}, Shape{1, 1, 261, 4}})
    for (const Activation a : {Activation::relu, Activation::relu6}) {
      out.push_back(batch_norm_case(s, a, Mode::train, B::none, seed++));
      out.push_back(batch_norm_case(s, a, Mode::eval, B::none, seed++));
      out.push_back(batch_norm_case(s, a, Mode::gradients, B::explicit_op, seed++));
    }
  out.push_back(batch_norm_case({2, 5, 3, 8}, Activation::relu6, Mode::gradients, B::tape, seed++));
  return out;
}

// Feature maps of the 2D backbone: a wide early one with relu, a deep late one without.
std::vector<OpCase> bench_cases() {
  return {batch_norm_case({1, 120, 160, 32}, Activation::relu, Mode::gradients, B::explicit_op, 1, true),
          batch_norm_case({1, 15, 20, 320}, Activation::none, Mode::gradients, B::explicit_op, 2, true)};
}

}  // namespace

OpFamily batch_norm_family() {
  return {"batch_norm", test_cases, bench_cases};
}

}  // namespace uniplane::test
