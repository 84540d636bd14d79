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

std::vector<OpCase> bench_cases() {
  return {attention_case({{100, 4800, 8, 32}, true, 0}, ops::AttentionKernel::automatic, false, 1)};
}

}  // namespace

OpFamily attention_family() {
  return {"attention", test_cases, bench_cases};
}

}  // namespace uniplane::test
