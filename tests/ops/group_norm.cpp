// Group norm (engine/ops/group_norm.h; its tape wrappers nn::group_norm / nn::group_norm_act) in the op
// harness, on odd shapes and several 256-row chunks:
//  - forward (y and the per-group stats; x in [2, 4] so centring and the Chan merge matter), tolerance
//    1e-5 + 1e-5 |y| (xhat is O(1)), also with the fused apply epilogue relu?(norm(x) + residual) on
//    rgba32f texels (C % 4 == 0, including a row view at a non-zero offset) and r32f texels (odd C);
//  - gradients of x, gamma and beta through ops::group_norm_backward, and of x, the residual, gamma and
//    beta through nn::group_norm_act with its ReLU (r32f and rgba32f paths), against central differences
//    (h = 1e-6, eps = 1e-3) of the double reference, tolerance 1e-5 max|g| + 1e-4 |g|.
// The costs are not checked: the dispatches follow the op's fixed 256-row chunking and its texel-width
// path (vec4 or scalar).
#include <algorithm>
#include <string>

#include "engine/nn/functional_sparse.h"
#include "engine/ops/group_norm.h"
#include "tests/ops/families.h"
#include "tests/reference/group_norm.h"

namespace uniplane::test {

namespace {

struct GroupNormShape {
  int64_t rows, c;
  int groups;
  int64_t first = 0;  // x is rows [first, first + rows) of a larger tensor (a view)
};

// Inputs x (rows + first, C), [residual,] gamma, beta; outputs y and the stats (y alone on the tape).
OpCase group_norm_case(const GroupNormShape& s, bool with_residual, bool relu, OpCase::Backward via,
                       uint64_t seed) {
  const bool gradients = via != OpCase::Backward::none;
  OpCase k;
  k.name = std::to_string(s.rows) + "x" + std::to_string(s.c) + "_g" + std::to_string(s.groups) +
           (s.first ? "_from" + std::to_string(s.first) : "") + (with_residual ? "_res" : "") +
           (relu ? "_relu" : "") + (via == OpCase::Backward::tape ? "_tape" : "");
  k.seed = seed;
  const float eps = gradients ? 1e-3f : 1e-5f;
  k.inputs.push_back({"x", {s.rows + s.first, s.c}, gradients ? -1.0 : 2.0, gradients ? 1.0 : 4.0});
  if (with_residual)
    k.inputs.push_back({"residual", {s.rows, s.c}, gradients ? -1.0 : -2.0, gradients ? 1.0 : 2.0});
  k.inputs.push_back({"gamma", {s.c}, 0.5, 1.5});
  k.inputs.push_back({"beta", {s.c}});
  const size_t g = with_residual ? 2 : 1;  // where gamma is
  k.forward = [s, with_residual, relu, eps, g](vk::Recorder& rec, nn::Tape* tape,
                                               const std::vector<Tensor>& in) {
    const Tensor x = s.first ? in[0].slice(s.first, s.first + s.rows) : in[0];
    const Tensor res = with_residual ? in[1] : Tensor();
    if (tape)
      return std::vector<Tensor>{
          nn::group_norm_act(rec, tape, x, in[g], in[g + 1], s.groups, eps, res, relu)};
    const Tensor y = Tensor::empty(x.context(), {s.rows, s.c}, DType::f32, "y");
    const Tensor stats = Tensor::empty(x.context(), {int64_t(s.groups), 2}, DType::f32, "stats");
    ops::group_norm_forward(rec, x, in[g], in[g + 1], s.groups, eps, y, stats, {res, relu});
    return std::vector<Tensor>{y, stats};
  };
  k.reference = [s, with_residual, relu, eps, g](const HostInputs& in) {
    const std::vector<double> x(in[0].begin() + s.first * s.c, in[0].end());
    auto y = ref::group_norm(x, s.rows, s.c, s.groups, in[g], in[g + 1], double(eps));
    for (size_t i = 0; i < y.size(); ++i) {
      if (with_residual) y[i] += in[1][i];
      if (relu) y[i] = std::max(y[i], 0.0);
    }
    return std::vector<std::vector<double>>{y, ref::group_norm_stats(x, s.rows, s.c, s.groups, double(eps))};
  };
  k.forward_tol = {1e-5, 1e-5};
  k.check_cost = false;
  if (!gradients) return k;
  k.backward_via = via;
  // Explicit cases have no residual: inputs x, gamma, beta.
  k.backward = [s](vk::Recorder& rec, const std::vector<Tensor>& x, const std::vector<Tensor>& y,
                   const Tensor& dy) {
    vk::Context& ctx = x[0].context();
    const std::vector<Tensor> dx{Tensor::empty(ctx, x[0].shape(), DType::f32, "dx"),
                                 Tensor::empty(ctx, {s.c}, DType::f32, "dgamma"),
                                 Tensor::empty(ctx, {s.c}, DType::f32, "dbeta")};
    ops::group_norm_backward(rec, x[0], x[1], y[1], s.groups, dy,
                             {{dx[0], false}, {dx[1], false}, {dx[2], false}});
    return dx;
  };
  k.fd_step = 1e-6;
  k.grad_tol = {0, 1e-4, 1e-5};
  return k;
}

std::vector<OpCase> test_cases() {
  using B = OpCase::Backward;
  std::vector<OpCase> out;
  uint64_t seed = 2;
  for (const GroupNormShape& s : {GroupNormShape{37, 12, 3}, {700, 32, 8}, {1, 5, 5}, {600, 17, 1}})
    out.push_back(group_norm_case(s, false, false, B::none, seed++));
  for (const GroupNormShape& s : {GroupNormShape{37, 12, 3}, {301, 20, 4, 4}, {13, 5, 5}, {600, 17, 1, 16}})
    for (const bool with_residual : {false, true})
      for (const bool relu : {false, true})
        out.push_back(group_norm_case(s, with_residual, relu, B::none, seed++));
  for (const GroupNormShape& s : {GroupNormShape{29, 6, 2}, {300, 4, 2}, {3, 3, 1}})
    out.push_back(group_norm_case(s, false, false, B::explicit_op, seed++));
  for (const GroupNormShape& s : {GroupNormShape{29, 6, 2}, {13, 8, 4}})
    out.push_back(group_norm_case(s, true, true, B::tape, seed++));
  return out;
}

// The sparse U-Net's voxel features.
std::vector<OpCase> bench_cases() {
  return {group_norm_case({65536, 32, 8}, false, false, OpCase::Backward::explicit_op, 1),
          group_norm_case({65536, 32, 8}, true, true, OpCase::Backward::none, 2)};
}

}  // namespace

OpFamily group_norm_family() {
  return {"group_norm", test_cases, bench_cases};
}

}  // namespace uniplane::test
