// Tape-aware batch norm (engine/ops/batch_norm.h) over the last (channel) axis, as a function and as a
// module with torch's BatchNorm2d names and semantics.
//
// nn::batch_norm: training: batch statistics, the running statistics updated in place, and with a tape
// the backward to x, gamma and beta. Inference (training == false): the running statistics and no
// backward (networks fold the norm into the preceding convolution instead; ops::batch_norm_fold).
//
// nn::BatchNorm: parameters weight (gamma, init 1) and bias (beta, init 0), both without weight decay;
// buffers running_mean (0), running_var (1) and num_batches_tracked (0, a scalar; F32 here, exact to
// 2^24). In training() the forward normalises with the batch statistics over all rows (N H W), updates
// running_mean / running_var with the momentum (running_var takes the unbiased variance, the
// normalisation the biased one, as torch), adds 1 to num_batches_tracked and touch()es the arena; in
// eval it normalises with the running statistics. params.activation (none by default: torch's module)
// is applied to the output in the same pass.
#pragma once

#include <cstdint>

#include "engine/nn/module.h"
#include "engine/nn/parameter.h"
#include "engine/nn/tape.h"
#include "engine/ops/batch_norm.h"
#include "engine/tensor.h"

namespace uniplane::nn {

// y = params.activation(batch norm of x), the activation fused (forward and backward).
// running_mean / running_var: C values each, updated in training (pass undefined tensors to skip that);
// num_batches_tracked (one value, optional) gets 1 added in training, in the statistics dispatch.
Tensor batch_norm(vk::Recorder& rec, Tape* tape, const Tensor& x, const Parameter& gamma,
                  const Parameter& beta, const Tensor& running_mean, const Tensor& running_var,
                  const ops::BatchNormParams& params, bool training,
                  const Tensor& num_batches_tracked = Tensor());

class BatchNorm : public Module {
 public:
  explicit BatchNorm(int64_t channels, const ops::BatchNormParams& params = {});
  // x: ... x C. Training needs more than one row (torch's rule: a variance of one value is undefined).
  Tensor forward(vk::Recorder& rec, const Tensor& x, Tape* tape = nullptr) const;

  int64_t channels() const { return weight_->shape[0]; }
  const ops::BatchNormParams& params() const { return params_; }
  Parameter& weight() const { return *weight_; }
  Parameter& bias() const { return *bias_; }
  Buffer& running_mean() const { return *running_mean_; }
  Buffer& running_var() const { return *running_var_; }
  Buffer& num_batches_tracked() const { return *num_batches_tracked_; }

 private:
  ops::BatchNormParams params_;
  Parameter* weight_;
  Parameter* bias_;
  Buffer* running_mean_;
  Buffer* running_var_;
  Buffer* num_batches_tracked_;
};

}  // namespace uniplane::nn
