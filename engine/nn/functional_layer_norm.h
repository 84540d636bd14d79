// Tape-aware layer norm over the last dimension (engine/ops/layer_norm.h), as functions and as a module
// with torch's LayerNorm names and semantics.
//
// nn::layer_norm: y = (x - mean) / sqrt(var + eps) * gamma + beta per row of x (..., C), the biased
// variance over the row's C channels; gamma and beta are C-value tensors (a Parameter's value or any
// tracked leaf). With a tape, gradients go to x, gamma and beta (each only if it requires grad).
// nn::add_layer_norm: LayerNorm(x + residual) in the same passes (the decoder's post-norm), gradients to
// x and residual as well (they may be the same tensor).
//
// nn::LayerNorm: parameters weight (gamma, init 1) and bias (beta, init 0), both without weight decay;
// eps 1e-5. Same in training and eval (no running statistics); forward() records on the tape only in
// training mode, as nn::Linear.
#pragma once

#include <cstdint>

#include "engine/nn/module.h"
#include "engine/nn/parameter.h"
#include "engine/nn/tape.h"
#include "engine/tensor.h"

namespace uniplane::nn {

Tensor layer_norm(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                  float eps = 1e-5f);
Tensor add_layer_norm(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& residual,
                      const Tensor& gamma, const Tensor& beta, float eps = 1e-5f);

class LayerNorm : public Module {
 public:
  explicit LayerNorm(int64_t channels, float eps = 1e-5f);
  // x: (..., C).
  Tensor forward(vk::Recorder& rec, const Tensor& x, Tape* tape = nullptr) const;
  // LayerNorm(x + residual).
  Tensor forward(vk::Recorder& rec, const Tensor& x, const Tensor& residual, Tape* tape) const;

  int64_t channels() const { return weight_->shape[0]; }
  float eps() const { return eps_; }
  Parameter& weight() const { return *weight_; }
  Parameter& bias() const { return *bias_; }

 private:
  float eps_;
  Parameter* weight_;
  Parameter* bias_;
};

}  // namespace uniplane::nn
