#include "engine/nn/functional_layer_norm.h"

#include <string>

#include "engine/nn/tape_grads.h"
#include "engine/ops/aliasing.h"
#include "engine/ops/layer_norm.h"
#include "engine/util/error.h"

namespace uniplane::nn {

namespace {

Tensor norm(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& residual, const Tensor& gamma,
            const Tensor& beta, float eps) {
  if (!x.defined() || x.rank() < 1) throw Error("nn::layer_norm: x must be a tensor of rank >= 1 (..., C)");
  Tensor y = Tensor::empty(x.context(), x.shape(), DType::f32, x.name() + ".ln");
  const ops::LayerNormStats stats = ops::layer_norm_stats(x);
  ops::layer_norm_forward(rec, x, gamma, beta, eps, y, stats, residual);
  if (!tape) return y;
  const bool has_res = residual.defined();
  const bool wx = tape->requires_grad(x), wr = has_res && tape->requires_grad(residual),
             wg = tape->requires_grad(gamma), wb = tape->requires_grad(beta);
  if (!wx && !wr && !wg && !wb) return y;
  tape->record(has_res ? "add_layer_norm" : "layer_norm", {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "layer_norm");
    ops::LayerNormGrads g;
    if (wg) g.dgamma = target_of(r, t, gamma);
    if (wb && !ops::same_elements(gamma, beta)) g.dbeta = target_of(r, t, beta);
    if (wx) g.dx = target_of(r, t, x);
    // x + x: one pass writes dx, a second one adds the same gradient again.
    const bool twice = wx && wr && ops::same_elements(x, residual);
    if (wr && !twice) g.dresidual = target_of(r, t, residual);
    ops::layer_norm_backward(r, x, gamma, stats, dy, g, residual);
    if (wb && ops::same_elements(gamma, beta)) {  // one tensor as both: its two gradients add up
      ops::LayerNormGrads gb;
      gb.dbeta = target_of(r, t, beta);
      ops::layer_norm_backward(r, x, gamma, stats, dy, gb, residual);
    }
    if (twice) {
      ops::LayerNormGrads again;
      again.dx = target_of(r, t, x);
      ops::layer_norm_backward(r, x, gamma, stats, dy, again, residual);
    }
  });
  return y;
}

}  // namespace

Tensor layer_norm(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                  float eps) {
  return norm(rec, tape, x, Tensor(), gamma, beta, eps);
}

Tensor add_layer_norm(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& residual,
                      const Tensor& gamma, const Tensor& beta, float eps) {
  if (!residual.defined()) throw Error("nn::add_layer_norm: the residual is undefined");
  return norm(rec, tape, x, residual, gamma, beta, eps);
}

LayerNorm::LayerNorm(int64_t channels, float eps) : eps_(eps) {
  if (channels < 1) throw Error("layer norm: channels must be >= 1, got " + std::to_string(channels));
  if (!(eps > 0)) throw Error("layer norm: eps must be positive, got " + std::to_string(eps));
  weight_ = &add_parameter("weight", {channels}, Init::constant(1), false);
  bias_ = &add_parameter("bias", {channels}, Init::zeros(), false);
}

Tensor LayerNorm::forward(vk::Recorder& rec, const Tensor& x, Tape* tape) const {
  return layer_norm(rec, training() ? tape : nullptr, x, weight_->value, bias_->value, eps_);
}

Tensor LayerNorm::forward(vk::Recorder& rec, const Tensor& x, const Tensor& residual, Tape* tape) const {
  return add_layer_norm(rec, training() ? tape : nullptr, x, residual, weight_->value, bias_->value, eps_);
}

}  // namespace uniplane::nn
