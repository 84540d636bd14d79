#include "host/decoder/decoder_layers.h"

#include "engine/nn/functional_attention.h"
#include "engine/nn/functional_elementwise.h"
#include "engine/util/error.h"

namespace uniplane::decoder {

Embedding::Embedding(int64_t rows, int64_t width) {
  weight_ = &add_parameter("weight", {rows, width}, nn::Init::normal(0, 1));
}

MultiheadAttention::MultiheadAttention(int64_t width, int64_t heads) : width_(width), heads_(heads) {
  if (heads < 1 || width % heads != 0)
    throw Error("multihead attention: " + std::to_string(heads) + " heads do not divide width " +
                std::to_string(width));
  q_proj_ = &add_module<nn::Linear>("q_proj", width, width);
  k_proj_ = &add_module<nn::Linear>("k_proj", width, width);
  v_proj_ = &add_module<nn::Linear>("v_proj", width, width);
  out_proj_ = &add_module<nn::Linear>("out_proj", width, width);
}

Tensor MultiheadAttention::forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& query, const Tensor& key,
                                   const Tensor& value, const Tensor& mask) const {
  const Tensor q = q_proj_->forward(rec, query, tape);
  const Tensor k = k_proj_->forward(rec, key, tape);
  const Tensor v = v_proj_->forward(rec, value, tape);
  ops::AttentionOptions o;
  o.heads = heads_;
  const Tensor a = nn::attention(rec, training() ? tape : nullptr, q, k, v, mask, o);
  return out_proj_->forward(rec, a, tape);
}

double MultiheadAttention::forward_flops(int64_t nq, int64_t nk) const {
  const double w = double(width_);
  return 2.0 * w * w * double(2 * nq + 2 * nk) + 4.0 * double(nq) * double(nk) * w;
}

CrossAttentionLayer::CrossAttentionLayer(int64_t width, int64_t heads, double eps) {
  attn_ = &add_module<MultiheadAttention>("multihead_attn", width, heads);
  norm_ = &add_module<nn::LayerNorm>("norm", width, float(eps));
}

Tensor CrossAttentionLayer::forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& tgt,
                                    const Tensor& query_pos, const Tensor& memory, const Tensor& key_in,
                                    const Tensor& mask) const {
  nn::Tape* t = training() ? tape : nullptr;
  const Tensor q_in = nn::add(rec, t, tgt, query_pos);
  const Tensor a = attn_->forward(rec, t, q_in, key_in, memory, mask);
  return norm_->forward(rec, tgt, a, t);
}

SelfAttentionLayer::SelfAttentionLayer(int64_t width, int64_t heads, double eps) {
  attn_ = &add_module<MultiheadAttention>("self_attn", width, heads);
  norm_ = &add_module<nn::LayerNorm>("norm", width, float(eps));
}

Tensor SelfAttentionLayer::forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& tgt,
                                   const Tensor& query_pos) const {
  nn::Tape* t = training() ? tape : nullptr;
  const Tensor qk = nn::add(rec, t, tgt, query_pos);
  const Tensor a = attn_->forward(rec, t, qk, qk, tgt, Tensor{});
  return norm_->forward(rec, tgt, a, t);
}

FfnLayer::FfnLayer(int64_t width, int64_t hidden, double eps) {
  linear1_ = &add_module<nn::Linear>("linear1", width, hidden, ops::Activation::relu);
  linear2_ = &add_module<nn::Linear>("linear2", hidden, width);
  norm_ = &add_module<nn::LayerNorm>("norm", width, float(eps));
}

Tensor FfnLayer::forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& tgt) const {
  nn::Tape* t = training() ? tape : nullptr;
  const Tensor h = linear2_->forward(rec, linear1_->forward(rec, tgt, t), t);
  return norm_->forward(rec, tgt, h, t);
}

double FfnLayer::forward_flops(int64_t rows) const {
  return 4.0 * double(rows) * double(linear1_->in_features()) * double(linear1_->out_features());
}

MaskEmbed::MaskEmbed(int64_t width, int64_t out) {
  auto& layers = add_module<nn::Module>("layers");
  layers_[0] = &layers.add_module<nn::Linear>("0", width, width, ops::Activation::relu);
  layers_[1] = &layers.add_module<nn::Linear>("1", width, width, ops::Activation::relu);
  layers_[2] = &layers.add_module<nn::Linear>("2", width, out);
}

Tensor MaskEmbed::forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& x) const {
  Tensor h = x;
  for (const nn::Linear* l : layers_) h = l->forward(rec, h, tape);
  return h;
}

double MaskEmbed::forward_flops(int64_t rows) const {
  double f = 0;
  for (const nn::Linear* l : layers_) f += 2.0 * double(rows) * double(l->in_features() * l->out_features());
  return f;
}

}  // namespace uniplane::decoder
