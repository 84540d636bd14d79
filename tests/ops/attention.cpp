// ops::attention_forward (fused and unfused) and the tape wrapper nn::attention in the op harness: the
// forward's out and lse for every shape of tests/support/attention_cases.h (masks with fully blocked,
// fully open and one-key rows and stray bits past Nk; forced tiny chunks) and both kernels, and the
// gradients of q, k and v through the tape against central differences (h = 1e-6) of the double forward.
// The masks are fixed per case (drawn from its seed), not differentiated inputs.
//
// Tolerances: inputs in [-1, 1], so scores stay within a few units and every output is a convex
// combination of values below 1: out atol 2e-5 + 1e-4 relative, lse 2e-5 + 1e-5 relative (float sums of
// up to a few hundred terms); gradients 1e-4 max|g| + 1e-6 absolute, 1e-3 relative. The dispatches' costs
// follow the fused kernel's chunking, chosen per device: not declared here.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "engine/nn/functional_attention.h"
#include "engine/ops/attention.h"
#include "tests/ops/families.h"
#include "tests/reference/attention.h"
#include "tests/support/attention_cases.h"

namespace uniplane::test {

namespace {

OpCase attention_case(const AttentionCase& a, ops::AttentionKernel kernel, bool gradients, uint64_t seed) {
  const ref::AttentionShape s = a.s;
  const int64_t ch = s.heads * s.d;
  OpCase c;
  char name[96];
  std::snprintf(name, sizeof name, "q%lld_k%lld_h%lldx%lld%s_chunk%lld_%s", (long long)s.nq, (long long)s.nk,
                (long long)s.heads, (long long)s.d, a.masked ? "_masked" : "", (long long)a.chunk_keys,
                kernel == ops::AttentionKernel::fused     ? "fused"
                : kernel == ops::AttentionKernel::unfused ? "unfused"
                                                          : "auto");
  c.name = name;
  c.inputs = {{"q", {s.nq, ch}}, {"k", {s.nk, ch}}, {"v", {s.nk, ch}}};
  c.seed = seed;
  std::vector<uint32_t> mask;
  if (a.masked) {
    nn::Rng rng(seed, "attention.mask");
    mask = random_attention_mask(rng, s);
  }
  ops::AttentionOptions o;
  o.heads = s.heads;
  o.kernel = kernel;
  o.chunk_keys = a.chunk_keys;
  c.forward = [s, ch, mask, o](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& x) {
    vk::Context& ctx = x[0].context();
    const Tensor m = mask.empty() ? Tensor() : Tensor::from(ctx, {s.nq, (s.nk + 31) / 32}, mask, "mask");
    if (tape) return std::vector<Tensor>{nn::attention(rec, tape, x[0], x[1], x[2], m, o)};
    const Tensor out = Tensor::empty(ctx, {s.nq, ch}, DType::f32, "out");
    const Tensor lse = Tensor::empty(ctx, {s.heads, s.nq}, DType::f32, "lse");
    ops::attention_forward(rec, x[0], x[1], x[2], m, out, lse, o);
    return std::vector<Tensor>{out, lse};
  };
  c.reference = [s, mask](const HostInputs& x) {
    std::vector<double> lse;
    std::vector<double> out = ref::attention(s, x[0], x[1], x[2], mask, 1.0 / std::sqrt(double(s.d)), &lse);
    return std::vector<std::vector<double>>{out, lse};
  };
  c.forward_tol = {2e-5, 1e-4};
  c.output_tol = {{2e-5, 1e-5}};
  c.check_cost = false;
  if (!gradients) return c;
  c.backward_via = OpCase::Backward::tape;
  c.grad_tol = {1e-6, 1e-3, 1e-4};
  return c;
}

const ops::AttentionKernel kKernels[] = {ops::AttentionKernel::fused, ops::AttentionKernel::unfused};

std::vector<OpCase> test_cases() {
  std::vector<OpCase> out;
  uint64_t seed = 21;
  for (const AttentionCase& a : attention_cases())
    for (const auto kernel : kKernels) out.push_back(attention_case(a, kernel, false, seed++));
  for (const auto kernel : kKernels)
    out.push_back(attention_case({{5, 19, 2, 4}, true, 8}, kernel, true, seed++));
  return out;
}

// The plane decoder's masked cross-attention: the small model (C 64, 4 heads, 32 queries) and the paper's
// (C 256, 8 heads, 100 queries) at 16k and 64k keys under a uniform random mask with 30 % of the bits set,
// fused (online softmax over key chunks) and unfused (GEMM + softmax + GEMM, the scores in memory), forward
// and backward. FLOPs as counted for attention: 4 Nq Nk C forward (QK^T, PV), 10 Nq Nk C backward (QK^T,
// dO V^T, P^T dO, dS K, dS^T Q; the fused kernel's recomputations not counted).
OpCase bench_case(int64_t channels, int64_t heads, int64_t nq, int64_t nk, ops::AttentionKernel kernel) {
  const ref::AttentionShape s{nq, nk, heads, channels / heads};
  OpCase c = attention_case({s, false, 0}, kernel, false, 7);
  char name[80];
  std::snprintf(name, sizeof name, "C%lld_h%lld_q%lld_k%lld_%s", (long long)channels, (long long)heads,
                (long long)nq, (long long)nk, kernel == ops::AttentionKernel::fused ? "fused" : "unfused");
  c.name = name;
  const int64_t words = (nk + 31) / 32;
  std::vector<uint32_t> mask(size_t(nq * words), 0u);
  nn::Rng rng(7, "attention.bench_mask");
  for (int64_t i = 0; i < nq; ++i)
    for (int64_t j = 0; j < nk; ++j)
      if (rng.uniform(0, 1) < 0.3) mask[size_t(i * words + j / 32)] |= 1u << (j % 32);
  ops::AttentionOptions o;
  o.heads = heads;
  o.kernel = kernel;
  // The mask is uploaded once, on the first run, and shared by the forward and the backward.
  auto m = std::make_shared<Tensor>();
  c.forward = [s, words, mask, o, m](vk::Recorder& rec, nn::Tape*, const std::vector<Tensor>& x) {
    vk::Context& ctx = x[0].context();
    if (!m->defined()) *m = Tensor::from(ctx, {s.nq, words}, mask, "mask");
    const Tensor out = Tensor::empty(ctx, x[0].shape(), DType::f32, "out");
    const Tensor lse = Tensor::empty(ctx, {s.heads, s.nq}, DType::f32, "lse");
    ops::attention_forward(rec, x[0], x[1], x[2], *m, out, lse, o);
    return std::vector<Tensor>{out, lse};
  };
  c.backward_via = OpCase::Backward::explicit_op;
  // The gradients too are allocated on the first run, so the temporaries column counts the op's own.
  auto g = std::make_shared<std::vector<Tensor>>();
  c.backward = [o, m, g](vk::Recorder& rec, const std::vector<Tensor>& x, const std::vector<Tensor>& y,
                         const Tensor& dy) {
    if (g->empty())
      for (const Tensor& t : x)
        g->push_back(Tensor::empty(t.context(), t.shape(), DType::f32, "d" + t.name()));
    const std::vector<Tensor>& d = *g;
    ops::attention_backward(rec, x[0], x[1], x[2], *m, y[0], y[1], dy,
                            {{d[0], false}, {d[1], false}, {d[2], false}}, o);
    return d;
  };
  c.flops = 4.0 * double(nq) * double(nk) * double(channels);
  c.backward_flops = 2.5 * c.flops;
  return c;
}

std::vector<OpCase> bench_cases() {
  std::vector<OpCase> out;
  for (const auto& [channels, heads, nq] : {std::tuple<int64_t, int64_t, int64_t>{64, 4, 32}, {256, 8, 100}})
    for (const int64_t nk : {16384, 65536})
      for (const auto kernel : kKernels) out.push_back(bench_case(channels, heads, nq, nk, kernel));
  return out;
}

}  // namespace

OpFamily attention_family() {
  return {"attention", test_cases, bench_cases};
}

}  // namespace uniplane::test
