// The unfused attention path (engine/ops/attention.h): per head, GEMM + masking + row softmax + GEMM and
// the matching GEMM / softmax backward, on Nq x Nk score temporaries reused from head to head.
#include <string>

#include "engine/ops/attention_internal.h"
#include "engine/ops/gemm.h"
#include "engine/ops/op_util.h"
#include "engine/ops/reduce.h"
#include "engine/ops/softmax.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops::attention_detail {

namespace {

constexpr VkFormat kFloat = VK_FORMAT_R32_SFLOAT;
constexpr VkFormat kUint = VK_FORMAT_R32_UINT;

// dst (rows, D) = head h's columns of src (rows, C), or (merge) head h's columns of dst (+)= src.
void head_columns(vk::Recorder& rec, const Tensor& src, const Tensor& dst, const Shape& s, int64_t h,
                  bool merge, bool accumulate) {
  vk::Context& ctx = src.context();
  const int64_t rows = merge ? src.dim(0) : dst.dim(0);
  const struct { uint32_t n, c, d, h; } push{uint32_t(rows), uint32_t(s.c), uint32_t(s.d), uint32_t(h)};
  rec.dispatch(
      ctx.pipelines().get("attention/unfused_heads",
                          vk::SpecConstants().set(0, kLocal1D).set_bool(1, merge).set_bool(2, accumulate)),
      {src.arg(kFloat), dst.arg()}, push, grid_1d(uint64_t(rows * s.d)),
      {merge ? "attention_merge_head" : "attention_split_head", s.text(), 0,
       8.0 * double(rows * s.d) * (accumulate ? 1.5 : 1.0)});
}

struct HeadTensors {
  Tensor qh, kh, vh, scores, probs;
};

HeadTensors head_tensors(vk::Context& ctx, const Shape& s) {
  return {Tensor::empty(ctx, {s.nq, s.d}, DType::f32, "attention_qh"),
          Tensor::empty(ctx, {s.nk, s.d}, DType::f32, "attention_kh"),
          Tensor::empty(ctx, {s.nk, s.d}, DType::f32, "attention_vh"),
          Tensor::empty(ctx, {s.nq, s.nk}, DType::f32, "attention_scores"),
          Tensor::empty(ctx, {s.nq, s.nk}, DType::f32, "attention_probs")};
}

// Splits head h of q, k, v and computes its masked scaled scores and their softmax.
void head_probabilities(vk::Recorder& rec, const Tensor& q, const Tensor& k, const Tensor& v,
                        const Tensor& mask, const Tensor& open, const HeadTensors& t, const Shape& s,
                        int64_t h) {
  vk::Context& ctx = q.context();
  head_columns(rec, q, t.qh, s, h, false, false);
  head_columns(rec, k, t.kh, s, h, false, false);
  head_columns(rec, v, t.vh, s, h, false, false);
  GemmOptions go;
  go.trans_b = true;
  go.alpha = s.scale;
  gemm(rec, t.qh, t.kh, t.scores, go);
  if (s.masked) {
    const struct { uint32_t nq, nk, words; } push{uint32_t(s.nq), uint32_t(s.nk), uint32_t(s.words)};
    rec.dispatch(ctx.pipelines().get("attention/unfused_mask", vk::SpecConstants().set(0, kLocal1D)),
                 {mask.arg(kUint), open.arg(kUint), t.scores.arg()}, push, grid_1d(uint64_t(s.nq * s.nk)),
                 {"attention_unfused_mask", s.text(), 0, 8.0 * double(s.nq * s.nk)});
  }
  softmax_rows(rec, t.scores, t.probs);
}

}  // namespace

void unfused_forward(vk::Recorder& rec, const Tensor& q, const Tensor& k, const Tensor& v, const Tensor& mask,
                     const Tensor& out, const Tensor& lse, const Shape& s) {
  vk::Context& ctx = q.context();
  const HeadTensors t = head_tensors(ctx, s);
  const Tensor oh = Tensor::empty(ctx, {s.nq, s.d}, DType::f32, "attention_oh");
  const Tensor score_max = Tensor::empty(ctx, {s.nq}, DType::f32, "attention_score_max");
  const Tensor prob_max = Tensor::empty(ctx, {s.nq}, DType::f32, "attention_prob_max");
  const Tensor open = s.masked ? open_rows(rec, mask, s) : Tensor();
  for (int64_t h = 0; h < s.heads; ++h) {
    head_probabilities(rec, q, k, v, mask, open, t, s, h);
    gemm(rec, t.probs, t.vh, oh);
    head_columns(rec, oh, out, s, h, true, false);
    max_rows(rec, t.scores, score_max);
    max_rows(rec, t.probs, prob_max);
    const struct { uint32_t nq, head; } push{uint32_t(s.nq), uint32_t(h)};
    rec.dispatch(ctx.pipelines().get("attention/unfused_lse", vk::SpecConstants().set(0, kLocal1D)),
                 {score_max.arg(kFloat), prob_max.arg(kFloat), lse.arg()}, push, grid_1d(uint64_t(s.nq)),
                 {"attention_unfused_lse", s.text(), 2.0 * double(s.nq), 12.0 * double(s.nq)});
  }
}

void unfused_backward(vk::Recorder& rec, const Tensor& q, const Tensor& k, const Tensor& v,
                      const Tensor& mask, const Tensor& dout, const AttentionGrads& grads, const Shape& s) {
  vk::Context& ctx = q.context();
  const HeadTensors t = head_tensors(ctx, s);
  const Tensor doh = Tensor::empty(ctx, {s.nq, s.d}, DType::f32, "attention_doh");
  const Tensor dqh = Tensor::empty(ctx, {s.nq, s.d}, DType::f32, "attention_dqh");
  const Tensor dkvh = Tensor::empty(ctx, {s.nk, s.d}, DType::f32, "attention_dkvh");
  const Tensor dprobs = Tensor::empty(ctx, {s.nq, s.nk}, DType::f32, "attention_dprobs");
  const Tensor open = s.masked ? open_rows(rec, mask, s) : Tensor();
  const bool want_scores = grads.dq.tensor.defined() || grads.dk.tensor.defined();
  for (int64_t h = 0; h < s.heads; ++h) {
    head_probabilities(rec, q, k, v, mask, open, t, s, h);
    head_columns(rec, dout, doh, s, h, false, false);
    if (grads.dv.tensor.defined()) {
      GemmOptions go;
      go.trans_a = true;
      gemm(rec, t.probs, doh, dkvh, go);  // P^T dO
      head_columns(rec, dkvh, grads.dv.tensor, s, h, true, grads.dv.accumulate);
    }
    if (!want_scores) continue;
    GemmOptions gp;
    gp.trans_b = true;
    gemm(rec, doh, t.vh, dprobs, gp);                       // dP = dO V^T
    softmax_rows_backward(rec, t.probs, dprobs, t.scores);  // dS (masked entries: P = 0, so 0)
    if (grads.dq.tensor.defined()) {
      GemmOptions go;
      go.alpha = s.scale;
      gemm(rec, t.scores, t.kh, dqh, go);  // scale dS K
      head_columns(rec, dqh, grads.dq.tensor, s, h, true, grads.dq.accumulate);
    }
    if (grads.dk.tensor.defined()) {
      GemmOptions go;
      go.trans_a = true;
      go.alpha = s.scale;
      gemm(rec, t.scores, t.qh, dkvh, go);  // scale dS^T Q
      head_columns(rec, dkvh, grads.dk.tensor, s, h, true, grads.dk.accumulate);
    }
  }
}

}  // namespace uniplane::ops::attention_detail
