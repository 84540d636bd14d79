// Multi-head scaled dot-product attention with a per-(query, key) boolean mask, forward and backward: the
// plane decoder's masked cross-attention of a few queries over many voxel keys, and its self-attention
// among the queries (Nk = Nq, no mask).
//
//   q (Nq, C), k (Nk, C), v (Nk, C) f32 row-major, C = heads * head_dim; head h uses columns
//   [h*D, (h+1)*D). mask: undefined (every query attends every key) or (Nq, ceil(Nk/32)) u32, bit (j % 32)
//   of word j / 32 set = query i may attend key j (bits at j >= Nk are ignored); one mask for all heads.
//   A query whose row has no bit set (below Nk) attends every key (Mask2Former's rule), so no row is empty.
//   out (Nq, C): out_i = sum_j p_ij v_j, p_i = softmax_j(scale q_i.k_j) over the attended keys, per head;
//   lse (heads, Nq) = log sum_j exp(scale q_i.k_j) over the attended keys (the backward rebuilds p from it).
//   scale 0 means 1/sqrt(head_dim). head_dim must be a multiple of 4 and at most kAttentionMaxHeadDim.
//
// Two formulations (AttentionKernel):
//  - fused (flash attention with split keys): never stores the Nq x Nk scores. The keys are cut into
//    chunks; one 8-lane group per (16 queries, head, chunk), 2 queries per lane, fetches 8 keys per step
//    (one per lane, texel fetches) and hands them around the group by constant rotations
//    (subgroupShuffle), keeping an online softmax (running max, sum, weighted sum of values) per query.
//    A second pass combines the chunks' partials in a fixed order. The backward takes delta_i =
//    rowsum(dout_i * out_i) per (query, head); dq by the same key-chunk gather and a fixed-order sum of
//    the chunks; dk and dv by an 8-lane group per (8 keys, head) looping over all queries. No float atomics,
//    so every result is bit-identical run to run. Temporaries: O(chunks * Nq * C), never O(Nq * Nk).
//    Needs subgroupShuffle and a subgroup size that is a multiple of 8 (lavapipe: 8; most GPUs: 32/64).
//  - unfused (the comparison path): per head, GEMM scores, masking, row softmax, GEMM with the values, and
//    the matching GEMM / softmax backward; temporaries O(Nq * Nk) per head.
// automatic is fused where the device allows it, unfused otherwise.
//
// On llvmpipe (65535 loop iterations per invocation) a chunk holds at most 8 * (65535 - 64) keys, the
// combines walk at most (65535 - 64) / 2 chunks and the dk/dv pass loops over Nq / 8 query blocks; each is
// checked (a clear error, never a truncated sum), and the automatic chunking stays within them.
#pragma once

#include <cstdint>

#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

inline constexpr int64_t kAttentionMaxHeadDim = 64;

enum class AttentionKernel { automatic, fused, unfused };

struct AttentionOptions {
  int64_t heads = 1;  // C = heads * head_dim; head h uses columns [h*D, (h+1)*D)
  float scale = 0;    // 0: 1/sqrt(head_dim)
  AttentionKernel kernel = AttentionKernel::automatic;  // automatic = fused where supported
  // Fused kernel: keys per chunk (a multiple of 8); 0 chooses from the shape (enough chunks to fill the
  // device when Nq * heads is small, few enough that the combine stays cheap). Tests force tiny chunks.
  int64_t chunk_keys = 0;
};

// out (Nq, C) and lse (heads, Nq) are overwritten; they must not overlap the inputs.
void attention_forward(vk::Recorder& rec, const Tensor& q, const Tensor& k, const Tensor& v,
                       const Tensor& mask, const Tensor& out, const Tensor& lse,
                       const AttentionOptions& options);

struct AttentionGrads {
  GradOut dq, dk, dv;  // undefined tensors are not computed
};

// out and lse are the forward's outputs for the same inputs, dout (Nq, C) the gradient arriving at out.
// dq (Nq, C), dk, dv (Nk, C) are overwritten or accumulated; they must not overlap each other or the
// inputs. The mask gets no gradient.
void attention_backward(vk::Recorder& rec, const Tensor& q, const Tensor& k, const Tensor& v,
                        const Tensor& mask, const Tensor& out, const Tensor& lse, const Tensor& dout,
                        const AttentionGrads& grads, const AttentionOptions& options);

// Mask bits from mask logits (Nq, Nk) f32: bits (Nq, ceil(Nk/32)) u32, bit set where logit >= threshold
// (sigmoid(x) >= 0.5 <=> x >= 0); NaN logits give 0; bits at j >= Nk are 0.
void attention_mask_from_logits(vk::Recorder& rec, const Tensor& logits, float threshold, const Tensor& bits);

// Whether the fused kernel runs on this context (automatic takes unfused where not).
bool attention_fused_supported(vk::Context& ctx);

// The keys per chunk the fused kernel uses for this shape (options.chunk_keys if set), and the chunk count.
struct AttentionChunking {
  int64_t chunk_keys = 0, chunks = 0;
};
AttentionChunking attention_chunking(vk::Context& ctx, int64_t nq, int64_t nk,
                                     const AttentionOptions& options);

}  // namespace uniplane::ops
