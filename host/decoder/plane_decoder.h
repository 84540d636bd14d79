// The plane decoder (UniPlane §3 "Transformers-based Plane Detection", DESIGN.md §7): Mask2Former's
// MultiScaleMaskedTransformerDecoder reduced to one scale, post-norm, with TrackFormer's track queries
// (research/ops-anchors.md §2-3). On one fragment with Nv finest voxels, their embeddings ξ (Nv, C_ξ)
// (host/volume_net/sparse_unet.h "embedding_pred") and Nk key rows (key_selection.h):
//
//   memory   = input_proj(ξ[key rows])                          (Nk, hidden); ξ itself when C_ξ = hidden
//   pos      = sine_encoding_3d(key voxel positions) | 0        (Nk, hidden), zero-padded past the largest
//                                                                 multiple of 6 (no gradient)
//   tgt      = [track queries; query_feat]                      (Nq = Nt + N, hidden)
//   tgt_pos  = [0; query_embed]                                 track queries have no positional part
//   heads(tgt) -> prediction 0 and the first attention mask
//   per layer l: tgt = cross_l(tgt, q = tgt + tgt_pos, k = memory + pos, v = memory, mask)
//                tgt = self_l(tgt, q = k = tgt + tgt_pos, v = tgt)
//                tgt = ffn_l(tgt)
//                heads(tgt) -> prediction l + 1 and the next layer's mask
//   heads(x): y = decoder_norm(x); class logits = class_embed(y) (Nq, 2: plane, no plane);
//             e = mask_embed(y) (Nq, C_ξ); mask logits = e · ξ^T over ALL Nv voxels (Nq, Nv);
//             attention mask bit (q, k) = (e_q · ξ[key k] >= 0), i.e. sigmoid >= 0.5 (detached; a query
//             whose bits are all zero attends to every key: engine/ops/attention.h).
// The positional encoding is the same for every layer (one scale), so Mask2Former's level embedding is
// left out: a learned constant added to every key would only shift the keys' projections' biases.
//
// Parameter names (safetensors through nn::save_checkpoint / load_checkpoint), Mask2Former's:
//   query_feat.weight, query_embed.weight (N, hidden); input_proj.{weight,bias} (only when C_ξ != hidden);
//   transformer_cross_attention_layers.<l>.multihead_attn.{q,k,v,out}_proj.{weight,bias},
//   ....norm.{weight,bias}; transformer_self_attention_layers.<l>.self_attn.{q,k,v,out}_proj.*, ....norm.*;
//   transformer_ffn_layers.<l>.{linear1,linear2,norm}.*; decoder_norm.*; class_embed.*;
//   mask_embed.layers.{0,1,2}.* (decoder_layers.h maps q/k/v_proj to PyTorch's in_proj_weight).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/nn/layers.h"
#include "engine/nn/module.h"
#include "engine/nn/tape.h"
#include "host/decoder/decoder_layers.h"
#include "host/decoder/key_selection.h"
#include "host/decoder/plane_decoder_config.h"

namespace uniplane::decoder {

struct DecoderInputs {
  Tensor xi;         // (Nv, config.input_channels()) f32: the finest level's voxel embeddings ξ, followed by
                     // their plane code (plane_code.h) when config.plane_code is on
  Tensor positions;  // (Nv, 3) f32: the voxels' centres in metres (the fragment's frame)
  Tensor key_rows;   // (Nk) i32: distinct rows of xi, 1 <= Nk <= Nv (select_key_rows)
  // The box the sine encoding normalises positions into (the fragment volume): origin and size in metres.
  std::array<float, 3> origin{0, 0, 0}, extent{1, 1, 1};
  Tensor track_queries;  // (Nt, hidden) f32: previous fragment's output embeddings, or undefined (Nt = 0)
};

struct DecoderPrediction {
  Tensor class_logits;  // (Nq, 2): [plane, no plane]
  Tensor mask_logits;   // (Nq, Nv)
};

struct DecoderOutputs {
  // layers + 1 predictions: from the raw queries, then after every layer (deep supervision).
  std::vector<DecoderPrediction> predictions;
  // (Nq, hidden): decoder_norm of the last layer's output, the embedding its heads read; rows [0, Nt) are
  // the track queries', then the learned queries'. The next fragment's track queries are rows of this.
  Tensor queries;
  int64_t track_count = 0;
};

class PlaneDecoder : public nn::Module {
 public:
  explicit PlaneDecoder(const PlaneDecoderConfig& config);

  const PlaneDecoderConfig& config() const { return config_; }
  // Records the whole forward (with the tape in training mode when given). Throws Error on inputs of the
  // wrong shape or dtype. The outputs stay valid after the recorder is submitted.
  DecoderOutputs forward(vk::Recorder& rec, nn::Tape* tape, const DecoderInputs& inputs) const;

  // Multiply-adds x 2 of one forward (projections, attention products, FFNs, heads, mask logits and the
  // attention masks' logits at the keys); norms, adds and softmax not counted. Backward ~ 2x.
  double forward_flops(int64_t voxels, int64_t keys, int64_t track_queries) const;
  // The attention products alone (QK^T and PV of every cross- and self-attention of one forward).
  double attention_flops(int64_t keys, int64_t track_queries) const;

 private:
  // decoder_norm, the class and mask heads on `tgt`; with `next_mask` the key-row mask bits for the next
  // cross-attention (a fresh tensor: the tape's attention backward reads each layer's own mask).
  DecoderPrediction heads(vk::Recorder& rec, nn::Tape* tape, const Tensor& tgt, const Tensor& xi,
                          const Tensor& xi_keys, Tensor* normed, Tensor* next_mask) const;

  PlaneDecoderConfig config_;
  const Embedding *query_feat_, *query_embed_;
  const nn::Linear* input_proj_ = nullptr;
  std::vector<const CrossAttentionLayer*> cross_;
  std::vector<const SelfAttentionLayer*> self_;
  std::vector<const FfnLayer*> ffn_;
  const nn::LayerNorm* decoder_norm_;
  const nn::Linear* class_embed_;
  const MaskEmbed* mask_embed_;
};

}  // namespace uniplane::decoder
