// Double-precision reference of ops::attention_forward / attention_backward (engine/ops/attention.h):
// plain per-head softmax attention over the attended keys, Mask2Former's open-row rule, the same mask
// bit layout (bit j % 32 of word j / 32 of row i; bits at j >= nk ignored).
#pragma once

#include <cstdint>
#include <vector>

namespace uniplane::ref {

struct AttentionShape {
  int64_t nq, nk, heads, d;  // C = heads * d
};

// Whether query i attends key j under `mask` ((nq, ceil(nk/32)) words; empty = every key).
bool attends(const AttentionShape& s, const std::vector<uint32_t>& mask, int64_t i, int64_t j);

// out (nq, C); lse (heads, nq) when non-null.
std::vector<double> attention(const AttentionShape& s, const std::vector<double>& q,
                              const std::vector<double>& k, const std::vector<double>& v,
                              const std::vector<uint32_t>& mask, double scale,
                              std::vector<double>* lse = nullptr);

struct AttentionGradsRef {
  std::vector<double> dq, dk, dv;
};
// Analytic gradients given dL/dout (nq, C).
AttentionGradsRef attention_backward(const AttentionShape& s, const std::vector<double>& q,
                                     const std::vector<double>& k, const std::vector<double>& v,
                                     const std::vector<uint32_t>& mask, double scale,
                                     const std::vector<double>& dout);

// bits (nq, ceil(nk/32)): logit >= threshold (NaN: 0).
std::vector<uint32_t> attention_mask_from_logits(int64_t nq, int64_t nk, const std::vector<double>& logits,
                                                 double threshold);

}  // namespace uniplane::ref
