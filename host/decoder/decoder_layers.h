// The building blocks of the plane decoder (plane_decoder.h), Mask2Former's
// (mask2former_transformer_decoder.py) with their parameter names, post-norm, no dropout (Mask2Former's
// DROPOUT 0.0):
//   Embedding            "weight" (rows, width), N(0, 1) like torch.nn.Embedding.
//   MultiheadAttention   "q_proj", "k_proj", "v_proj", "out_proj" Linears (width -> width, biases). PyTorch's
//                        nn.MultiheadAttention keeps the three input projections stacked: in_proj_weight =
//                        [q_proj.weight; k_proj.weight; v_proj.weight] (3·width, width) and in_proj_bias =
//                        [q_proj.bias; k_proj.bias; v_proj.bias]; out_proj is the same.
//   CrossAttentionLayer  "multihead_attn", "norm": norm(tgt + attn(q = tgt + query_pos, k = memory + pos,
//                        v = memory, mask)).
//   SelfAttentionLayer   "self_attn", "norm": norm(tgt + attn(q = k = tgt + query_pos, v = tgt)).
//   FfnLayer             "linear1", "linear2", "norm": norm(tgt + linear2(relu(linear1(tgt)))).
//   MaskEmbed            "layers.0", "layers.1", "layers.2": Linear, ReLU, Linear, ReLU, Linear
//   (Mask2Former's MLP).
// Every forward records on the tape only in training mode and only when a tape is given.
#pragma once

#include <cstdint>

#include "engine/nn/functional_layer_norm.h"
#include "engine/nn/layers.h"
#include "engine/nn/module.h"
#include "engine/nn/tape.h"
#include "engine/ops/attention.h"

namespace uniplane::decoder {

class Embedding : public nn::Module {
 public:
  Embedding(int64_t rows, int64_t width);
  const Tensor& value() const { return weight_->value; }

 private:
  nn::Parameter* weight_;
};

class MultiheadAttention : public nn::Module {
 public:
  MultiheadAttention(int64_t width, int64_t heads);
  // out_proj(attention(q_proj(query), k_proj(key), v_proj(value), mask)); query (Nq, width), key and value
  // (Nk, width); mask undefined or (Nq, ceil(Nk / 32)) u32 bits (engine/ops/attention.h).
  Tensor forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& query, const Tensor& key,
                 const Tensor& value, const Tensor& mask) const;
  int64_t heads() const { return heads_; }
  // Multiply-adds x 2 of one forward: the four projections and the two attention products.
  double forward_flops(int64_t nq, int64_t nk) const;

 private:
  int64_t width_, heads_;
  const nn::Linear *q_proj_, *k_proj_, *v_proj_, *out_proj_;
};

class CrossAttentionLayer : public nn::Module {
 public:
  CrossAttentionLayer(int64_t width, int64_t heads, double eps);
  // key_in = memory + pos (the caller adds it once for every layer).
  Tensor forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& tgt, const Tensor& query_pos,
                 const Tensor& memory, const Tensor& key_in, const Tensor& mask) const;
  const MultiheadAttention& attention() const { return *attn_; }

 private:
  const MultiheadAttention* attn_;
  const nn::LayerNorm* norm_;
};

class SelfAttentionLayer : public nn::Module {
 public:
  SelfAttentionLayer(int64_t width, int64_t heads, double eps);
  Tensor forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& tgt, const Tensor& query_pos) const;
  const MultiheadAttention& attention() const { return *attn_; }

 private:
  const MultiheadAttention* attn_;
  const nn::LayerNorm* norm_;
};

class FfnLayer : public nn::Module {
 public:
  FfnLayer(int64_t width, int64_t hidden, double eps);
  Tensor forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& tgt) const;
  double forward_flops(int64_t rows) const;

 private:
  const nn::Linear *linear1_, *linear2_;
  const nn::LayerNorm* norm_;
};

class MaskEmbed : public nn::Module {
 public:
  MaskEmbed(int64_t width, int64_t out);
  Tensor forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& x) const;
  double forward_flops(int64_t rows) const;

 private:
  const nn::Linear* layers_[3];
};

}  // namespace uniplane::decoder
