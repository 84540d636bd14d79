// Layer norm (engine/ops/layer_norm.h; its tape wrappers nn::layer_norm / nn::add_layer_norm) in the op
// harness, plain and with a residual.
//  - forward (y, mean, rstd; inputs offset by +3 so a one-pass variance would lose digits) for C in {6,
//    37, 66, 96, 2048} (r32f and rgba32f texels) and N in {1, 37, 301} (one and two 256-row chunks),
//    tolerance 2e-5 + 2e-5 |want|;
//  - gradients through the tape wrappers to x, the residual, gamma and beta against central differences
//    (h = 1e-5) of the double forward, tolerance 1e-5 max|g| + 1e-4 |g|.
// FLOPs (7 + 3 r) and bytes (8 + 4 r) per element (r = 1 with a residual), plus 8 bytes per row and per
// channel.
#include <string>

#include "engine/nn/functional_layer_norm.h"
#include "engine/ops/layer_norm.h"
#include "tests/ops/families.h"
#include "tests/reference/layer_norm.h"

namespace uniplane::test {

namespace {

constexpr float kEps = 1e-5f;

// Inputs x, [residual,] gamma, beta.
OpCase layer_norm_case(int64_t rows, int64_t c, bool with_res, bool gradients, uint64_t seed) {
  OpCase k;
  k.name = std::to_string(rows) + "x" + std::to_string(c) + (with_res ? "_res" : "");
  k.seed = seed;
  const double lo = gradients ? -2 : 2, hi = gradients ? 2 : 4;
  k.inputs.push_back({"x", {rows, c}, lo, hi});
  if (with_res) k.inputs.push_back({"residual", {rows, c}});
  k.inputs.push_back({"gamma", {c}, 0.5, 1.5});
  k.inputs.push_back({"beta", {c}});
  const size_t g = with_res ? 2 : 1;  // where gamma is
  k.forward = [with_res, g](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& in) {
    if (tape)
      return std::vector<Tensor>{with_res
                                     ? nn::add_layer_norm(rec, tape, in[0], in[1], in[g], in[g + 1], kEps)
                                     : nn::layer_norm(rec, tape, in[0], in[g], in[g + 1], kEps)};
    const Tensor y = Tensor::empty(in[0].context(), in[0].shape(), DType::f32, "y");
    const ops::LayerNormStats st = ops::layer_norm_stats(in[0]);
    ops::layer_norm_forward(rec, in[0], in[g], in[g + 1], kEps, y, st, with_res ? in[1] : Tensor());
    return std::vector<Tensor>{y, st.mean, st.rstd};
  };
  k.reference = [rows, c, with_res, g](const HostInputs& in) {
    const auto v = with_res ? ref::add(in[0], in[1]) : in[0];
    ref::LayerNormRef r = ref::layer_norm(v, rows, c, in[g], in[g + 1], kEps);
    return std::vector<std::vector<double>>{r.y, r.mean, r.rstd};
  };
  k.forward_tol = {2e-5, 2e-5};
  const double n = double(rows * c), r = with_res ? 1 : 0;
  k.flops = (7 + 3 * r) * n;
  k.bytes = (8 + 4 * r) * n + 8.0 * double(rows) + 8.0 * double(c);
  if (!gradients) return k;
  k.backward_via = OpCase::Backward::tape;
  k.fd_step = 1e-5;
  k.grad_tol = {0, 1e-4, 1e-5};
  return k;
}

std::vector<OpCase> test_cases() {
  std::vector<OpCase> out;
  uint64_t seed = 5;
  for (const auto& [rows, c] : std::vector<std::pair<int64_t, int64_t>>{
           {1, 6}, {37, 6}, {301, 37}, {37, 66}, {301, 96}, {1, 2048}, {37, 2048}})
    for (const bool with_res : {false, true})
      out.push_back(layer_norm_case(rows, c, with_res, false, seed++));
  for (const auto& [rows, c] : std::vector<std::pair<int64_t, int64_t>>{{5, 6}, {3, 96}})
    for (const bool with_res : {false, true}) out.push_back(layer_norm_case(rows, c, with_res, true, seed++));
  return out;
}

std::vector<OpCase> bench_cases() {
  return {layer_norm_case(16384, 64, true, false, 1), layer_norm_case(16384, 256, true, false, 2)};
}

}  // namespace

OpFamily layer_norm_family() {
  return {"layer_norm", test_cases, bench_cases};
}

}  // namespace uniplane::test
