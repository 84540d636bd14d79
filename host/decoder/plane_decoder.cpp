#include "host/decoder/plane_decoder.h"

#include <string>

#include "engine/nn/functional_elementwise.h"
#include "engine/nn/functional_rows.h"
#include "engine/nn/functional_sparse.h"
#include "engine/ops/attention.h"
#include "engine/ops/basic.h"
#include "engine/ops/positional_encoding.h"
#include "engine/ops/sparse_voxels.h"
#include "engine/util/error.h"

namespace uniplane::decoder {

namespace {

void check_input(const Tensor& t, const Shape& want, DType dtype, const char* what) {
  if (!t.defined()) throw Error(std::string("plane decoder: input ") + what + " is undefined");
  if (t.shape() != want || t.dtype() != dtype)
    throw Error(std::string("plane decoder: input ") + what + " is " + shape_string(t.shape()) + " " +
                dtype_name(t.dtype()) + ", expected " + shape_string(want) + " " + dtype_name(dtype));
}

Tensor zeros(vk::Recorder& rec, vk::Context& ctx, Shape shape, const char* name) {
  Tensor z = Tensor::empty(ctx, std::move(shape), DType::f32, name);
  ops::fill(rec, z, 0.0f);
  return z;
}

}  // namespace

PlaneDecoder::PlaneDecoder(const PlaneDecoderConfig& config) : config_(config) {
  config_.validate("plane decoder config");
  const int64_t h = config_.hidden, eps_heads = config_.heads;
  const double eps = config_.norm_eps;
  query_feat_ = &add_module<Embedding>("query_feat", config_.queries, h);
  query_embed_ = &add_module<Embedding>("query_embed", config_.queries, h);
  if (config_.input_channels() != h)
    input_proj_ = &add_module<nn::Linear>("input_proj", config_.input_channels(), h);
  auto& cross = add_module<nn::Module>("transformer_cross_attention_layers");
  auto& self = add_module<nn::Module>("transformer_self_attention_layers");
  auto& ffn = add_module<nn::Module>("transformer_ffn_layers");
  for (int64_t l = 0; l < config_.layers; ++l) {
    const std::string name = std::to_string(l);
    cross_.push_back(&cross.add_module<CrossAttentionLayer>(name, h, eps_heads, eps));
    self_.push_back(&self.add_module<SelfAttentionLayer>(name, h, eps_heads, eps));
    ffn_.push_back(&ffn.add_module<FfnLayer>(name, h, config_.ffn, eps));
  }
  decoder_norm_ = &add_module<nn::LayerNorm>("decoder_norm", h, float(eps));
  class_embed_ = &add_module<nn::Linear>("class_embed", h, 2);
  mask_embed_ = &add_module<MaskEmbed>("mask_embed", h, config_.input_channels());
}

DecoderPrediction PlaneDecoder::heads(vk::Recorder& rec, nn::Tape* tape, const Tensor& tgt, const Tensor& xi,
                                      const Tensor& xi_keys, Tensor* normed, Tensor* next_mask) const {
  const Tensor y = decoder_norm_->forward(rec, tgt, tape);
  if (normed) *normed = y;
  DecoderPrediction p;
  p.class_logits = class_embed_->forward(rec, y, tape);
  const Tensor e = mask_embed_->forward(rec, tape, y);
  p.mask_logits = nn::matmul_nt(rec, tape, e, xi);
  if (next_mask) {
    const int64_t nq = tgt.dim(0), nk = xi_keys.dim(0);
    const Tensor key_logits = nn::matmul_nt(rec, nullptr, e, xi_keys);  // detached
    *next_mask = Tensor::empty(tgt.context(), {nq, (nk + 31) / 32}, DType::u32, "decoder.attention_mask");
    ops::attention_mask_from_logits(rec, key_logits, 0.0f, *next_mask);
  }
  return p;
}

DecoderOutputs PlaneDecoder::forward(vk::Recorder& rec, nn::Tape* tape, const DecoderInputs& in) const {
  nn::Tape* t = training() ? tape : nullptr;
  const int64_t h = config_.hidden;
  if (!in.xi.defined() || in.xi.rank() != 2) throw Error("plane decoder: input xi must be (Nv, C_xi) f32");
  const int64_t nv = in.xi.dim(0);
  check_input(in.xi, {nv, config_.input_channels()}, DType::f32, "xi");
  check_input(in.positions, {nv, 3}, DType::f32, "positions");
  if (!in.key_rows.defined() || in.key_rows.rank() != 1)
    throw Error("plane decoder: input key_rows must be (Nk) i32");
  const int64_t nk = in.key_rows.dim(0);
  check_input(in.key_rows, {nk}, DType::i32, "key_rows");
  if (nk < 1 || nk > nv)
    throw Error("plane decoder: " + std::to_string(nk) + " key rows for " + std::to_string(nv) +
                " voxels (need 1 <= Nk <= Nv)");
  for (int i = 0; i < 3; ++i)
    if (!(in.extent[size_t(i)] > 0))
      throw Error("plane decoder: the encoding extent must be positive on every axis");
  const int64_t nt = in.track_queries.defined() ? in.track_queries.dim(0) : 0;
  if (nt > 0) check_input(in.track_queries, {nt, h}, DType::f32, "track_queries");

  // Keys and values.
  const Tensor xi_keys = nn::gather_rows(rec, t, in.xi, in.key_rows);
  const Tensor memory = input_proj_ ? input_proj_->forward(rec, xi_keys, t) : xi_keys;
  ops::SineEncoding3dOptions so;
  so.origin = in.origin;
  so.extent = in.extent;
  so.temperature = float(config_.position_temperature);
  Tensor pos =
      Tensor::empty(in.xi.context(), {nk, config_.position_channels()}, DType::f32, "decoder.key_pos");
  ops::sine_encoding_3d(rec, ops::gather_rows(rec, in.positions, in.key_rows), so, pos);
  if (config_.position_channels() < h)
    pos = nn::concat_columns(rec, nullptr, pos,
                             zeros(rec, in.xi.context(), {nk, h - config_.position_channels()}, "pos.pad"));
  const Tensor key_in = nn::add(rec, t, memory, pos);

  // Queries: track queries first, with a zero positional part.
  Tensor tgt = query_feat_->value(), query_pos = query_embed_->value();
  if (nt > 0) {
    tgt = nn::concat_rows(rec, t, in.track_queries, tgt);
    query_pos = nn::concat_rows(rec, t, zeros(rec, in.xi.context(), {nt, h}, "track_pos"), query_pos);
  }

  DecoderOutputs out;
  out.track_count = nt;
  const bool masked = config_.masked_attention;
  Tensor mask, normed;
  out.predictions.push_back(heads(rec, t, tgt, in.xi, xi_keys, &normed, masked ? &mask : nullptr));
  for (size_t l = 0; l < cross_.size(); ++l) {
    tgt = cross_[l]->forward(rec, t, tgt, query_pos, memory, key_in, mask);
    tgt = self_[l]->forward(rec, t, tgt, query_pos);
    tgt = ffn_[l]->forward(rec, t, tgt);
    const bool more = l + 1 < cross_.size();
    out.predictions.push_back(heads(rec, t, tgt, in.xi, xi_keys, &normed, masked && more ? &mask : nullptr));
  }
  out.queries = normed;
  return out;
}

double PlaneDecoder::forward_flops(int64_t voxels, int64_t keys, int64_t track_queries) const {
  const double nq = double(config_.queries + track_queries), nk = double(keys),
               cx = double(config_.input_channels());
  double f = input_proj_ ? 2.0 * nk * cx * double(config_.hidden) : 0.0;
  for (size_t l = 0; l < cross_.size(); ++l)
    f += cross_[l]->attention().forward_flops(int64_t(nq), keys) +
         self_[l]->attention().forward_flops(int64_t(nq), int64_t(nq)) + ffn_[l]->forward_flops(int64_t(nq));
  const double head = 2.0 * nq * double(config_.hidden) * 2 + mask_embed_->forward_flops(int64_t(nq)) +
                      2.0 * nq * double(voxels) * cx;
  const double predictions = double(cross_.size() + 1);
  const double mask_logits_at_keys =
      config_.masked_attention ? double(cross_.size()) * 2.0 * nq * nk * cx : 0.0;
  return f + predictions * head + mask_logits_at_keys;
}

double PlaneDecoder::attention_flops(int64_t keys, int64_t track_queries) const {
  const double nq = double(config_.queries + track_queries), hd = double(config_.hidden);
  return double(cross_.size()) * 4.0 * nq * (double(keys) + nq) * hd;
}

}  // namespace uniplane::decoder
