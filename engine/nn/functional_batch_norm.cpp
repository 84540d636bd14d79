#include "engine/nn/functional_batch_norm.h"

#include "engine/nn/tape_grads.h"
#include "engine/util/error.h"

namespace uniplane::nn {

Tensor batch_norm(vk::Recorder& rec, Tape* tape, const Tensor& x, const Parameter& gamma,
                  const Parameter& beta, const Tensor& running_mean, const Tensor& running_var,
                  const ops::BatchNormParams& params, bool training, const Tensor& num_batches_tracked) {
  if (!gamma.value.defined() || !beta.value.defined())
    throw Error("batch_norm: parameters '" + gamma.name + "' / '" + beta.name + "' are not materialised");
  if (x.rank() < 2)
    throw Error("batch_norm: x '" + x.name() + "' is " + shape_string(x.shape()) + ", expected rank >= 2");
  Tensor y = Tensor::empty(x.context(), x.shape(), DType::f32, gamma.name + ".out");
  if (!training) {
    ops::batch_norm_forward_eval(rec, x, gamma.value, beta.value, running_mean, running_var, params, y);
    return y;
  }
  const int64_t c = x.dim(x.rank() - 1);
  const Tensor stats = Tensor::empty(x.context(), {2 * c}, DType::f32, gamma.name + ".stats");
  ops::batch_norm_forward_train(rec, x, gamma.value, beta.value, running_mean, running_var, params, y, stats,
                                num_batches_tracked);
  if (!tape) return y;
  const bool wx = tape->requires_grad(x), wg = tape->requires_grad(gamma.value),
             wb = tape->requires_grad(beta.value);
  if (!wx && !wg && !wb) return y;
  const Tensor g = gamma.value, b = beta.value;
  const ops::Activation act = params.activation;
  tape->record("batch_norm " + gamma.name, {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "batch_norm");
    ops::BatchNormGrads grads;
    if (wx) grads.dx = target_of(r, t, x);
    if (wg) grads.dgamma = target_of(r, t, g);
    if (wb) grads.dbeta = target_of(r, t, b);
    ops::batch_norm_backward(r, x, g, b, stats, dy, act, grads);
  });
  return y;
}

BatchNorm::BatchNorm(int64_t channels, const ops::BatchNormParams& params) : params_(params) {
  if (channels < 1) throw Error("batch norm: channels must be >= 1, got " + std::to_string(channels));
  weight_ = &add_parameter("weight", {channels}, Init::constant(1), false);
  bias_ = &add_parameter("bias", {channels}, Init::zeros(), false);
  running_mean_ = &add_buffer("running_mean", {channels}, 0.0f);
  running_var_ = &add_buffer("running_var", {channels}, 1.0f);
  num_batches_tracked_ = &add_buffer("num_batches_tracked", {}, 0.0f);
}

Tensor BatchNorm::forward(vk::Recorder& rec, const Tensor& x, Tape* tape) const {
  if (!training())
    return batch_norm(rec, nullptr, x, *weight_, *bias_, running_mean_->value, running_var_->value, params_,
                      false);
  if (x.rank() >= 1 && x.numel() <= channels())
    throw Error("batch norm '" + weight_->name + "': training needs more than one value per channel, x '" +
                x.name() + "' is " + shape_string(x.shape()));
  const Tensor y = batch_norm(rec, tape, x, *weight_, *bias_, running_mean_->value, running_var_->value,
                              params_, true, num_batches_tracked_->value);
  arena().touch();
  return y;
}

}  // namespace uniplane::nn
