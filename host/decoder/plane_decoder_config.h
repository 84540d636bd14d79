// Settings of the plane decoder (host/decoder/plane_decoder.h), one JSON object; every field optional
// (the defaults are the `small` preset):
//   "hidden":      width of the queries, keys and values, the decoder's d_model (Mask2Former HIDDEN_DIM).
//                  Default 64 (paper: 256).
//   "heads":       attention heads of every cross- and self-attention; must divide "hidden" into head
//                  widths that are multiples of 4 up to 64 (engine/ops/attention.h) (Mask2Former NHEADS).
//                  Default 4 (paper: 8).
//   "layers":      decoder layers, each masked cross-attention -> self-attention -> FFN (Mask2Former
//                  DEC_LAYERS - 1: the raw queries give one more prediction). Default 3 (paper: 9).
//   "queries":     learned queries N (Mask2Former NUM_OBJECT_QUERIES; UniPlane §4.1 "The number of detection
//                  queries is 100"); track queries come on top. Default 32 (paper: 100).
//   "ffn":         hidden width of each layer's feed-forward network (DIM_FEEDFORWARD). Default 256
//                  (paper: 2048).
//   "embedding_channels": C_ξ, the channels of the voxel embedding ξ the decoder reads: must equal the
//                  U-Net config's "embedding_channels" (host/volume_net/sparse_unet_config.h, the
//                  "embedding_pred" head). Default: that config's default (32).
//   "key_threshold": τ, a voxel is a key candidate when sigmoid(its finest occupancy logit) >= τ (the
//                  paper's sparse attention over occupied voxels). In (0, 1). Default 0.5.
//   "key_cap":     most keys per fragment; more candidates are reduced by "key_cap_rule". Default 16384
//                  (paper: 65536, the largest fragment set of `uniplane bench decoder`).
//   "key_cap_rule": "random" (default): a seeded uniform subset of the candidates, so every plane keeps
//                  keys in proportion to its voxels and the attention over the subset is an unbiased
//                  sample of the attention over all candidates; "top_occupancy": the candidates with the
//                  highest occupancy logits (deterministic, but it concentrates keys on the most confident
//                  surfaces and can leave small or faint planes without keys).
//   "position_temperature": temperature of the sine encoding of the key voxels' positions (Mask2Former's
//                  PositionEmbeddingSine, 10000). Default 10000.
//   "norm_eps":    epsilon of every LayerNorm (PyTorch's default). Default 1e-5.
//   "masked_attention": the cross-attention sees only the keys the previous prediction's mask holds
//                  (Mask2Former); false attends to every key (MaskFormer-style, for ablations). Default true.
//   "plane_code":  the decoder reads ξ' = [ξ, plane code] instead of ξ: each voxel's own plane prediction
//                  (normal, offset, centre vote) as kPlaneCodeChannels fixed, sign-free features
//                  (host/decoder/plane_code.h), detached. With them a query's mask logit e·ξ' can express
//                  minus the squared distance between a voxel's plane and the query's, so the masks start
//                  from the geometry the heads already predict instead of waiting for ξ to learn it.
//                  Default false (the paper's ξ alone).
// Presets: "small" = the defaults (the CPU default); "paper" = hidden 256, 8 heads, 9 layers, 100 queries,
// FFN 2048, key cap 65536 (Mask2Former's COCO settings with UniPlane's query count).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace uniplane::volume_net {
struct SparseUNetConfig;
}

namespace uniplane::decoder {

enum class KeyCapRule { random, top_occupancy };
const char* key_cap_rule_name(KeyCapRule r);

struct PlaneDecoderConfig {
  int64_t hidden = 64;
  int64_t heads = 4;
  int64_t layers = 3;
  int64_t queries = 32;
  int64_t ffn = 256;
  int64_t embedding_channels = 32;
  double key_threshold = 0.5;
  int64_t key_cap = 16384;
  KeyCapRule key_cap_rule = KeyCapRule::random;
  double position_temperature = 10000;
  double norm_eps = 1e-5;
  bool masked_attention = true;
  bool plane_code = false;

  static PlaneDecoderConfig small();
  static PlaneDecoderConfig paper();
  // "small" or "paper"; throws naming the choices otherwise.
  static PlaneDecoderConfig preset(const std::string& name);

  // Fields override the defaults (the small preset). Throws Error naming `source` and the field for
  // unknown fields, wrong types or values out of range.
  static PlaneDecoderConfig from_json(const nlohmann::json& j, const std::string& source);
  nlohmann::json to_json() const;
  void validate(const std::string& source) const;
  // Throws Error naming `source` unless embedding_channels is the U-Net's (its "embedding_pred" width ξ).
  void check_unet(const volume_net::SparseUNetConfig& unet, const std::string& source) const;

  // Channels of the sine encoding of a key's position: the largest multiple of 6 (sin and cos per axis)
  // not above `hidden`; the encoding is zero-padded to `hidden` columns.
  int64_t position_channels() const { return hidden / 6 * 6; }
  // Channels of the decoder's voxel input: C_ξ, plus the plane code's when plane_code is on.
  int64_t input_channels() const;
};

// A preset name, or the path of a JSON file holding the config.
PlaneDecoderConfig load_plane_decoder_config(const std::string& name_or_path);

}  // namespace uniplane::decoder
