// Which finest-level voxels the plane decoder's cross-attention reads (the paper's sparse attention over
// occupied voxels): rows whose occupancy probability sigmoid(logit) >= the config's key_threshold τ, at most
// key_cap of them, reduced by the config's key_cap_rule (plane_decoder_config.h says why random is the
// default). Host-side: the occupancy logits are downloaded once per fragment anyway (the keep rule).
#pragma once

#include <cstdint>
#include <vector>

#include "host/decoder/plane_decoder_config.h"

namespace uniplane::decoder {

// Distinct rows in increasing order (gathers then read ξ front to back). The random rule draws a uniform
// subset of key_cap candidates from nn::Rng(seed) (the same seed gives the same subset); top_occupancy
// keeps the key_cap largest logits (ties to the lower row). A fragment with no candidate gives an empty
// list: the caller decides (the decoder needs at least one key). Throws on a non-finite logit.
std::vector<int32_t> select_key_rows(const std::vector<float>& occupancy_logits,
                                     const PlaneDecoderConfig& config, uint64_t seed);

}  // namespace uniplane::decoder
