// ops::attention_backward (fused and unfused) and attention_mask_from_logits against the double reference
// (tests/reference/attention.h) on fixed seeds and the odd shapes and masks of
// tests/support/attention_cases.h; the chunk count; bit-identical repeated fused backwards; partial
// gradients; bad shapes throw. The forward on every shape and kernel and the tape wrapper's gradients against
// central differences are op-harness cases (tests/ops/attention.cpp).
//
// Tolerances: inputs in [-1, 1], so scores stay within a few units and every output is a convex
// combination of values below 1: out atol 2e-5 + 1e-4 relative (float sums of up to a few hundred
// terms). Gradients sum up to Nk (or Nq) products below a few units: atol 5e-5 + 2e-4 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "engine/nn/functional_attention.h"
#include "engine/nn/functional_elementwise.h"
#include "engine/nn/rng.h"
#include "engine/ops/attention.h"
#include "engine/ops/rows.h"
#include "engine/tensor.h"
#include "engine/vk/recorder.h"
#include "tests/reference/attention.h"
#include "tests/reference/compare.h"
#include "tests/reference/losses.h"
#include "tests/support/attention_cases.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::random_floats;
using test::widen;

class Attention : public test::VkTest {};

using Case = test::AttentionCase;
const std::vector<Case>& kCases = test::attention_cases();

struct Inputs {
  std::vector<float> q, k, v;
  std::vector<uint32_t> mask;
};

Inputs random_inputs(nn::Rng& rng, const Case& c) {
  const int64_t ch = c.s.heads * c.s.d;
  Inputs in{random_floats(rng, size_t(c.s.nq * ch)),
            random_floats(rng, size_t(c.s.nk * ch)),
            random_floats(rng, size_t(c.s.nk * ch)),
            {}};
  if (c.masked) in.mask = test::random_attention_mask(rng, c.s);
  return in;
}

struct Device {
  Tensor q, k, v, mask;
};

Device upload(vk::Context& ctx, const Case& c, const Inputs& in) {
  const int64_t ch = c.s.heads * c.s.d;
  Device d{Tensor::from(ctx, {c.s.nq, ch}, in.q, "q"), Tensor::from(ctx, {c.s.nk, ch}, in.k, "k"),
           Tensor::from(ctx, {c.s.nk, ch}, in.v, "v"), Tensor()};
  if (c.masked) d.mask = Tensor::from(ctx, {c.s.nq, (c.s.nk + 31) / 32}, in.mask, "mask");
  return d;
}

ops::AttentionOptions options_of(const Case& c, ops::AttentionKernel kernel) {
  ops::AttentionOptions o;
  o.heads = c.s.heads;
  o.kernel = kernel;
  o.chunk_keys = c.chunk_keys;
  return o;
}

std::string name_of(const Case& c) {
  return "Nq " + std::to_string(c.s.nq) + " Nk " + std::to_string(c.s.nk) + " heads " +
         std::to_string(c.s.heads) + " x " + std::to_string(c.s.d) + (c.masked ? " masked" : "") + " chunk " +
         std::to_string(c.chunk_keys);
}

const ops::AttentionKernel kKernels[] = {ops::AttentionKernel::fused, ops::AttentionKernel::unfused};

// 301 keys in chunks of 8: 38 chunks (the chunkings themselves are op-harness cases).
TEST_F(Attention, ChunkCount) {
  EXPECT_EQ(ops::attention_chunking(ctx(), 11, 301, options_of({{11, 301, 2, 8}, true, 8}, {})).chunks, 38);
}

TEST_F(Attention, BackwardMatchesReference) {
  nn::Rng rng(23);
  for (const Case& c : kCases) {
    SCOPED_TRACE(name_of(c));
    const int64_t ch = c.s.heads * c.s.d;
    const Inputs in = random_inputs(rng, c);
    const Device d = upload(ctx(), c, in);
    const auto dout_v = random_floats(rng, size_t(c.s.nq * ch));
    const Tensor dout = Tensor::from(ctx(), {c.s.nq, ch}, dout_v, "dout");
    const double scale = 1.0 / std::sqrt(double(c.s.d));
    const auto want =
        ref::attention_backward(c.s, widen(in.q), widen(in.k), widen(in.v), in.mask, scale, widen(dout_v));
    const auto base_q = random_floats(rng, in.q.size()), base_k = random_floats(rng, in.k.size()),
               base_v = random_floats(rng, in.v.size());
    // Fused: twice (bit-identical), overwriting or accumulating by case; unfused: once, overwriting.
    const bool fused_accumulates = (&c - kCases.data()) % 2 == 1;
    for (const auto kernel : kKernels) {
      for (const bool accumulate : {kernel == ops::AttentionKernel::fused && fused_accumulates}) {
        SCOPED_TRACE(std::string(kernel == ops::AttentionKernel::fused ? "fused" : "unfused") +
                     (accumulate ? " accumulate" : ""));
        const ops::AttentionOptions o = options_of(c, kernel);
        const Tensor out = Tensor::empty(ctx(), {c.s.nq, ch}, DType::f32, "out");
        const Tensor lse = Tensor::empty(ctx(), {c.s.heads, c.s.nq}, DType::f32, "lse");
        std::vector<float> first_q;
        for (int run = 0; run < (kernel == ops::AttentionKernel::fused ? 2 : 1); ++run) {
          const Tensor dq = Tensor::from(ctx(), d.q.shape(), base_q, "dq");
          const Tensor dk = Tensor::from(ctx(), d.k.shape(), base_k, "dk");
          const Tensor dv = Tensor::from(ctx(), d.v.shape(), base_v, "dv");
          vk::Recorder rec(ctx());
          ops::attention_forward(rec, d.q, d.k, d.v, d.mask, out, lse, o);
          ops::attention_backward(rec, d.q, d.k, d.v, d.mask, out, lse, dout,
                                  {{dq, accumulate}, {dk, accumulate}, {dv, accumulate}}, o);
          rec.submit_and_wait();
          const auto gq = dq.download<float>();
          if (run == 1) {
            EXPECT_EQ(gq, first_q) << "repeated fused backward differs";
            continue;
          }
          first_q = gq;
          const auto add = [&](std::vector<double> w, const std::vector<float>& b) {
            if (accumulate)
              for (size_t i = 0; i < w.size(); ++i) w[i] += b[i];
            return w;
          };
          EXPECT_TRUE(ref::all_close(gq, add(want.dq, base_q), 5e-5, 2e-4)) << "dq";
          EXPECT_TRUE(ref::all_close(dk.download<float>(), add(want.dk, base_k), 5e-5, 2e-4)) << "dk";
          EXPECT_TRUE(ref::all_close(dv.download<float>(), add(want.dv, base_v), 5e-5, 2e-4)) << "dv";
        }
      }
    }
  }
}

TEST_F(Attention, PartialGradientsOnly) {
  const Case c{{9, 77, 2, 8}, true, 16};
  nn::Rng rng(24);
  const Inputs in = random_inputs(rng, c);
  const Device d = upload(ctx(), c, in);
  const auto dout_v = random_floats(rng, size_t(9 * 16));
  const Tensor dout = Tensor::from(ctx(), {9, 16}, dout_v, "dout");
  const auto want = ref::attention_backward(c.s, widen(in.q), widen(in.k), widen(in.v), in.mask,
                                            1.0 / std::sqrt(8.0), widen(dout_v));
  for (const auto kernel : kKernels) {
    const ops::AttentionOptions o = options_of(c, kernel);
    const Tensor out = Tensor::empty(ctx(), {9, 16}, DType::f32, "out");
    const Tensor lse = Tensor::empty(ctx(), {2, 9}, DType::f32, "lse");
    const Tensor dk = Tensor::empty(ctx(), {77, 16}, DType::f32, "dk");
    const Tensor dv = Tensor::empty(ctx(), {77, 16}, DType::f32, "dv");
    vk::Recorder rec(ctx());
    ops::attention_forward(rec, d.q, d.k, d.v, d.mask, out, lse, o);
    ops::attention_backward(rec, d.q, d.k, d.v, d.mask, out, lse, dout, {{}, {dk, false}, {}}, o);
    ops::attention_backward(rec, d.q, d.k, d.v, d.mask, out, lse, dout, {{}, {}, {dv, false}}, o);
    rec.submit_and_wait();
    EXPECT_TRUE(ref::all_close(dk.download<float>(), want.dk, 5e-5, 2e-4));
    EXPECT_TRUE(ref::all_close(dv.download<float>(), want.dv, 5e-5, 2e-4));
  }
}

TEST_F(Attention, NoTapeRecordsNothing) {
  const Case c{{3, 10, 1, 4}, false, 0};
  nn::Rng rng(26);
  const Inputs in = random_inputs(rng, c);
  const Device d = upload(ctx(), c, in);
  vk::Recorder rec(ctx());
  const Tensor out = nn::attention(rec, nullptr, d.q, d.k, d.v, Tensor(), options_of(c, {}));
  rec.submit_and_wait();
  EXPECT_TRUE(ref::all_close(out.download<float>(),
                             ref::attention(c.s, widen(in.q), widen(in.k), widen(in.v), {}, 0.5), 2e-5,
                             1e-4));
}

TEST_F(Attention, MaskFromLogitsMatchesReference) {
  nn::Rng rng(27);
  for (const auto& [nq, nk] : {std::pair<int64_t, int64_t>{7, 45}, {3, 32}, {5, 301}, {1, 1}}) {
    SCOPED_TRACE(std::to_string(nq) + "x" + std::to_string(nk));
    auto lv = random_floats(rng, size_t(nq * nk), -2, 2);
    for (size_t i = 0; i < lv.size(); i += 7) lv[i] = 0.0f;  // on the threshold: set
    lv[lv.size() / 2] = std::numeric_limits<float>::quiet_NaN();
    for (const float threshold : {0.0f, 0.5f}) {
      const Tensor logits = Tensor::from(ctx(), {nq, nk}, lv, "logits");
      const Tensor bits = Tensor::empty(ctx(), {nq, (nk + 31) / 32}, DType::u32, "bits");
      vk::Recorder rec(ctx());
      ops::attention_mask_from_logits(rec, logits, threshold, bits);
      rec.submit_and_wait();
      EXPECT_EQ(bits.download<uint32_t>(), ref::attention_mask_from_logits(nq, nk, widen(lv), threshold));
    }
  }
}

TEST_F(Attention, RejectsBadShapes) {
  const auto f = [&](std::vector<int64_t> shape, DType t = DType::f32) {
    return Tensor::empty(ctx(), Shape(shape.begin(), shape.end()), t, "t");
  };
  const Tensor q = f({7, 16}), k = f({45, 16}), v = f({45, 16}), out = f({7, 16}), lse = f({2, 7});
  const Tensor mask = f({7, 2}, DType::u32);
  ops::AttentionOptions o;
  o.heads = 2;
  vk::Recorder rec(ctx());
  EXPECT_NO_THROW(ops::attention_forward(rec, q, k, v, mask, out, lse, o));
  EXPECT_THROW(ops::attention_forward(rec, q, f({45, 12}), v, mask, out, lse, o), Error);  // C differs
  EXPECT_THROW(ops::attention_forward(rec, q, k, f({44, 16}), mask, out, lse, o), Error);  // Nk differs
  EXPECT_THROW(ops::attention_forward(rec, q, k, v, f({7, 3}, DType::u32), out, lse, o), Error);  // words
  EXPECT_THROW(ops::attention_forward(rec, q, k, v, f({7, 2}), out, lse, o), Error);  // mask dtype
  EXPECT_THROW(ops::attention_forward(rec, q, k, v, mask, f({7, 15}), lse, o), Error);
  EXPECT_THROW(ops::attention_forward(rec, q, k, v, mask, out, f({1, 7}), o), Error);
  EXPECT_THROW(ops::attention_forward(rec, q, k, v, mask, q, lse, o), Error);  // out overlaps q
  ops::AttentionOptions bad = o;
  bad.heads = 3;  // does not divide 16
  EXPECT_THROW(ops::attention_forward(rec, q, k, v, mask, out, lse, bad), Error);
  bad.heads = 8;  // head_dim 2
  EXPECT_THROW(ops::attention_forward(rec, q, k, v, mask, out, f({8, 7}), bad), Error);
  bad = o;
  bad.chunk_keys = 12;  // not a multiple of 8
  EXPECT_THROW(ops::attention_forward(rec, q, k, v, mask, out, lse, bad), Error);
  if (ops::loop_iteration_limit(ctx().caps()) != UINT64_MAX) {
    bad.chunk_keys = 8 * 65536;  // one invocation would loop past llvmpipe's limit
    EXPECT_THROW(ops::attention_forward(rec, q, k, v, mask, out, lse, bad), Error);
  }
  const Tensor wide_q = f({7, 72}), wide_k = f({45, 72}), wide_out = f({7, 72}), wide_lse = f({1, 7});
  ops::AttentionOptions one;  // head_dim 72 > 64
  EXPECT_THROW(ops::attention_forward(rec, wide_q, wide_k, wide_k, Tensor(), wide_out, wide_lse, one), Error);
  const Tensor dout = f({7, 16});
  EXPECT_THROW(ops::attention_backward(rec, q, k, v, mask, out, lse, dout, {{f({7, 8}), false}, {}, {}}, o),
               Error);
  EXPECT_THROW(ops::attention_backward(rec, q, k, v, mask, out, lse, dout, {{}, {f({7, 16}), false}, {}}, o),
               Error);
  const Tensor dkv = f({45, 16});  // one target for two gradients
  EXPECT_THROW(
      ops::attention_backward(rec, q, k, v, mask, out, lse, dout, {{}, {dkv, false}, {dkv, true}}, o), Error);
  EXPECT_THROW(ops::attention_mask_from_logits(rec, f({7, 45}), 0.0f, f({7, 1}, DType::u32)), Error);
  EXPECT_THROW(ops::attention_mask_from_logits(rec, f({7, 45}), 0.0f, f({7, 2})), Error);
}

}  // namespace
}  // namespace uniplane
