#include "engine/nn/functional_attention.h"

#include "engine/nn/tape_grads.h"
#include "engine/util/error.h"

namespace uniplane::nn {

Tensor attention(vk::Recorder& rec, Tape* tape, const Tensor& q, const Tensor& k, const Tensor& v,
                 const Tensor& mask, const ops::AttentionOptions& options) {
  if (!q.defined() || q.rank() != 2) throw Error("attention: q must be (Nq, C)");
  if (options.heads < 1) throw Error("attention: heads must be positive");
  Tensor out = Tensor::empty(q.context(), {q.dim(0), q.dim(1)}, DType::f32, "attention.out");
  Tensor lse = Tensor::empty(q.context(), {options.heads, q.dim(0)}, DType::f32, "attention.lse");
  ops::attention_forward(rec, q, k, v, mask, out, lse, options);
  if (!tape) return out;
  const bool wants_q = tape->requires_grad(q), wants_k = tape->requires_grad(k),
             wants_v = tape->requires_grad(v);
  if (!wants_q && !wants_k && !wants_v) return out;
  tape->record("attention", {out}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dout = upstream(t, out, "attention");
    ops::AttentionGrads g;
    if (wants_q) g.dq = target_of(r, t, q);
    if (wants_k) g.dk = target_of(r, t, k);
    if (wants_v) g.dv = target_of(r, t, v);
    ops::attention_backward(r, q, k, v, mask, out, lse, dout, g, options);
  });
  return out;
}

}  // namespace uniplane::nn
