// Double-precision reference of the plane decoder's forward (host/decoder/plane_decoder.h): the same
// sequence (heads on the raw queries, then per layer masked cross-attention, self-attention, FFN, each
// post-norm, and the heads), parameters by their dotted names, Eigen matrices. The positional encoding of
// the keys is an input (Nk, hidden), already zero-padded: engine/ops/positional_encoding is checked by its
// own reference.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace uniplane::ref {

struct PlaneDecoderShapeRef {
  int64_t hidden = 0, heads = 1, layers = 1, queries = 1, ffn = 1, embedding_channels = 1;
  double eps = 1e-5;
  bool masked_attention = true;
};

struct PlaneDecoderPredictionRef {
  std::vector<double> class_logits;  // (Nq, 2)
  std::vector<double> mask_logits;   // (Nq, Nv)
};

struct PlaneDecoderRef {
  std::vector<PlaneDecoderPredictionRef> predictions;  // layers + 1
  std::vector<double> queries;                         // (Nq, hidden): decoder_norm of the last layer
  // Per layer: which (query, key) pairs the cross-attention let through (row-major Nq x Nk, after the
  // empty-row rule), and the smallest |mask logit| at the key rows that decided it.
  std::vector<std::vector<bool>> attended;
  double min_key_logit_margin = 1e300;
};

using ParamValues = std::map<std::string, std::vector<double>>;

// xi (Nv, C_xi); key_rows (Nk); key_pos (Nk, hidden); track (Nt, hidden), Nt may be 0.
PlaneDecoderRef plane_decoder(const PlaneDecoderShapeRef& shape, const ParamValues& params,
                              const std::vector<double>& xi, int64_t voxels,
                              const std::vector<int32_t>& key_rows, const std::vector<double>& key_pos,
                              const std::vector<double>& track, int64_t track_count);

}  // namespace uniplane::ref
