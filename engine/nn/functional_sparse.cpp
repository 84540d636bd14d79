#include "engine/nn/functional_sparse.h"

#include <string>

#include "engine/nn/tape_grads.h"
#include "engine/ops/concat.h"
#include "engine/ops/elementwise.h"
#include "engine/ops/group_norm.h"
#include "engine/ops/sparse_conv.h"
#include "engine/util/error.h"

namespace uniplane::nn {

Tensor sparse_conv(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& weight, const Tensor& bias,
                   const Tensor& nbr, const Tensor& nbr_t, ops::Activation act) {
  if (!weight.defined() || weight.rank() != 3) throw Error("sparse_conv: the weight must be (K, Cin, Cout)");
  if (!nbr.defined() || nbr.rank() != 2) throw Error("sparse_conv: the kernel map nbr must be (K, n_out)");
  Tensor y = Tensor::empty(x.context(), {nbr.dim(1), weight.dim(2)}, DType::f32, "sparse_conv.out");
  ops::sparse_conv_forward(rec, x, weight, bias, nbr, act, y);
  if (!tape) return y;
  const bool wants_x = tape->requires_grad(x), wants_w = tape->requires_grad(weight),
             wants_b = bias.defined() && tape->requires_grad(bias);
  if (!wants_x && !wants_w && !wants_b) return y;
  tape->record("sparse_conv", {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "sparse_conv");
    ops::SparseConvGrads g;
    if (wants_x) g.dx = target_of(r, t, x);
    if (wants_w) g.dweight = target_of(r, t, weight);
    if (wants_b) g.dbias = target_of(r, t, bias);
    Tensor dz;
    if (act != ops::Activation::none || wants_b) dz = Tensor::empty(y.context(), y.shape(), DType::f32, "dz");
    ops::sparse_conv_backward(r, x, weight, nbr, nbr_t, act, y, dy, dz, g);
  });
  return y;
}

Tensor concat_columns(vk::Recorder& rec, Tape* tape, const Tensor& a, const Tensor& b) {
  if (!a.defined() || !b.defined() || a.rank() != 2 || b.rank() != 2)
    throw Error("concat_columns: both inputs must be (rows, channels) matrices");
  Tensor y = Tensor::empty(a.context(), {a.dim(0), a.dim(1) + b.dim(1)}, DType::f32, "concat.out");
  ops::concat_columns(rec, a, b, y);
  if (!tape) return y;
  const bool wants_a = tape->requires_grad(a), wants_b = tape->requires_grad(b);
  if (!wants_a && !wants_b) return y;
  tape->record("concat_columns", {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "concat_columns");
    // The split needs both targets; a part nobody wants goes to scratch.
    ops::GradOut ga =
        wants_a ? target_of(r, t, a) : ops::GradOut{Tensor::empty(a.context(), a.shape()), false};
    ops::GradOut gb =
        wants_b ? target_of(r, t, b) : ops::GradOut{Tensor::empty(b.context(), b.shape()), false};
    ops::concat_columns_backward(r, dy, ga, gb);
  });
  return y;
}

Tensor group_norm(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                  int groups, float eps) {
  if (!x.defined() || x.rank() != 2) throw Error("group_norm: x must be (voxels, channels)");
  Tensor y = Tensor::empty(x.context(), x.shape(), DType::f32, "group_norm.out");
  Tensor stats =
      Tensor::empty(x.context(), {int64_t(std::max(groups, 1)), 2}, DType::f32, "group_norm.stats");
  ops::group_norm_forward(rec, x, gamma, beta, groups, eps, y, stats);
  if (!tape) return y;
  const bool wants_x = tape->requires_grad(x),
             wants_p = tape->requires_grad(gamma) || tape->requires_grad(beta);
  if (!wants_x && !wants_p) return y;
  tape->record("group_norm", {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "group_norm");
    ops::GroupNormGrads g;
    if (wants_x) g.dx = target_of(r, t, x);
    if (wants_p) {  // both or neither: use the tape's accumulating gradients (zero-filled on first use)
      g.dgamma = {t.grad(r, gamma), true};
      g.dbeta = {t.grad(r, beta), true};
    }
    ops::group_norm_backward(r, x, gamma, stats, groups, dy, g);
  });
  return y;
}

Tensor group_norm_act(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                      int groups, float eps, const Tensor& residual, bool relu) {
  if (!x.defined() || x.rank() != 2) throw Error("group_norm_act: x must be (voxels, channels)");
  Tensor y = Tensor::empty(x.context(), x.shape(), DType::f32, relu ? "group_norm.relu" : "group_norm.out");
  Tensor stats =
      Tensor::empty(x.context(), {int64_t(std::max(groups, 1)), 2}, DType::f32, "group_norm.stats");
  ops::group_norm_forward(rec, x, gamma, beta, groups, eps, y, stats, {residual, relu});
  if (!tape) return y;
  const bool wants_x = tape->requires_grad(x),
             wants_p = tape->requires_grad(gamma) || tape->requires_grad(beta),
             wants_r = residual.defined() && tape->requires_grad(residual);
  if (!wants_x && !wants_p && !wants_r) return y;
  tape->record("group_norm_act", {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "group_norm_act");
    // dz = dy · [y > 0] (y > 0 exactly where the pre-ReLU sum is), the gradient of norm(x) + residual.
    Tensor dz = dy;
    if (relu) {
      dz = Tensor::empty(y.context(), y.shape(), DType::f32, "group_norm_act.dz");
      ops::activation_backward(r, ops::Activation::relu, y, dy, dz);
    }
    if (wants_r) {
      const Tensor g = t.grad(r, residual);
      ops::add(r, g, dz, g);
    }
    if (!wants_x && !wants_p) return;
    ops::GroupNormGrads g;
    if (wants_x) g.dx = target_of(r, t, x);
    if (wants_p) {
      g.dgamma = {t.grad(r, gamma), true};
      g.dbeta = {t.grad(r, beta), true};
    }
    ops::group_norm_backward(r, x, gamma, stats, groups, dz, g);
  });
  return y;
}

}  // namespace uniplane::nn
