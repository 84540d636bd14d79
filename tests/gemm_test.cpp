// ops::gemm against the double-precision reference, for every formulation (the CPU subgroup-rotation
// kernel on packed operands, or unpacked ones where k is contiguous and K a multiple of the tile's k-unroll,
// and the CPU direct small-problem kernel, each forced by GemmOptions::path, and the GPU shared-memory tiled
// kernel, forced by its own context), all transpose combinations, alpha/beta, bias with each activation, odd
// sizes, chunked packing and split grids.
//
// Tolerance: |C - C_ref| <= 2e-7 * (K + 4) * (|alpha| S + |beta| |C0| + |bias|) + 1e-6 per element, where
// S = sum_k |op(A)_ik| |op(B)_kj|: the worst-case float32 rounding bound of a K-term sum (~K * 6e-8 * S),
// with slack. A missing or repeated k term moves an element by about S / K, far above it.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/ops/gemm.h"
#include "engine/tensor.h"
#include "engine/vk/profiler.h"
#include "tests/reference/gemm.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using ops::Activation;

struct Case {
  int64_t m, n, k;
  bool trans_a = false, trans_b = false;
  float alpha = 1.0f, beta = 0.0f;
  bool bias = false;
  Activation act = Activation::none;
  uint64_t max_packed_bytes = 0;
  ops::GemmPath path = ops::GemmPath::packed;
  ops::GemmTile tile;  // automatic unless a test forces one
};

std::string describe(const Case& c) {
  return std::to_string(c.m) + "x" + std::to_string(c.n) + "x" + std::to_string(c.k) + " " +
         (c.trans_a ? "t" : "n") + (c.trans_b ? "t" : "n") + " alpha=" + std::to_string(c.alpha) +
         " beta=" + std::to_string(c.beta) + (c.bias ? " bias" : "") + " act=" + ops::activation_name(c.act);
}

std::vector<float> random_vector(size_t n, std::mt19937& rng, float lo = -1.0f, float hi = 1.0f) {
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

// Runs one case on `ctx` and checks every element against the reference.
void check_case(vk::Context& ctx, const Case& c, uint32_t seed) {
  SCOPED_TRACE(describe(c));
  std::mt19937 rng(seed);
  const auto a = random_vector(size_t(c.m * c.k), rng);
  const auto b = random_vector(size_t(c.k * c.n), rng);
  const auto c0 = random_vector(size_t(c.m * c.n), rng);
  const auto bias = c.bias ? random_vector(size_t(c.n), rng) : std::vector<float>{};
  Tensor ta = Tensor::from(ctx, c.trans_a ? Shape{c.k, c.m} : Shape{c.m, c.k}, a, "a");
  Tensor tb = Tensor::from(ctx, c.trans_b ? Shape{c.n, c.k} : Shape{c.k, c.n}, b, "b");
  Tensor tc = Tensor::from(ctx, {c.m, c.n}, c0, "c");
  ops::GemmOptions o;
  o.trans_a = c.trans_a;
  o.trans_b = c.trans_b;
  o.alpha = c.alpha;
  o.beta = c.beta;
  o.activation = c.act;
  o.max_packed_bytes = c.max_packed_bytes;
  o.path = c.path;
  o.tile = c.tile;
  if (c.bias) o.bias = Tensor::from(ctx, {c.n}, bias, "bias");
  vk::Recorder rec(ctx);
  ops::gemm(rec, ta, tb, tc, o);
  rec.submit_and_wait();
  const auto got = tc.download<float>();
  const ref::GemmRef want =
      ref::gemm(c.m, c.n, c.k, a, b, c0, bias, c.trans_a, c.trans_b, c.alpha, c.beta, c.act);
  int bad = 0;
  for (int64_t i = 0; i < c.m; ++i)
    for (int64_t j = 0; j < c.n; ++j) {
      const size_t e = size_t(i * c.n + j);
      const double size = std::abs(c.alpha) * want.scale[e] + std::abs(c.beta) * std::abs(c0[e]) +
                          (c.bias ? std::abs(bias[size_t(j)]) : 0.0);
      const double tol = 2e-7 * double(c.k + 4) * size + 1e-6;
      if (!(std::abs(got[e] - want.c[e]) <= tol) && bad++ < 5)
        ADD_FAILURE() << "C[" << i << "][" << j << "] = " << got[e] << ", reference " << want.c[e]
                      << " (tolerance " << tol << ")";
    }
  EXPECT_EQ(bad, 0) << "elements out of tolerance";
}

enum class Kernels { cpu, gpu };

// A context of its own with profiling on, for tests that read which dispatches ran.
std::unique_ptr<vk::Context> profiled_context(vk::KernelTarget kernels) {
  vk::ContextOptions o;
  o.kernels = kernels;
  o.profile = true;
  return test::TestDevice::get().make_context(o);
}

class Gemm : public test::VkTest {
 protected:
  static void SetUpTestSuite() {
    vk::ContextOptions o;
    o.kernels = vk::KernelTarget::cpu;
    cpu_ = test::TestDevice::get().make_context(o);
    o.kernels = vk::KernelTarget::gpu;
    gpu_ = test::TestDevice::get().make_context(o);
  }
  static void TearDownTestSuite() {
    cpu_.reset();
    gpu_.reset();
  }
  static vk::Context& context(Kernels k) { return k == Kernels::cpu ? *cpu_ : *gpu_; }
  // The packed rotation kernel and the direct kernel on the CPU context, the tiled one on the GPU one.
  static void check_both(const Case& c, uint32_t seed) {
    for (Kernels k : {Kernels::cpu, Kernels::gpu}) {
      SCOPED_TRACE(std::string("kernel ") + ops::gemm_kernel_name(context(k)));
      check_case(context(k), c, seed);
    }
    Case direct = c;
    direct.path = ops::GemmPath::direct;
    SCOPED_TRACE("kernel direct");
    check_case(context(Kernels::cpu), direct, seed);
  }

 private:
  static std::unique_ptr<vk::Context> cpu_, gpu_;
};
std::unique_ptr<vk::Context> Gemm::cpu_, Gemm::gpu_;

TEST_F(Gemm, KernelsAreTheIntendedOnes) {
  EXPECT_EQ(ops::gemm_kernel_name(context(Kernels::gpu)), "tiled");
  // lavapipe has 8-lane subgroups and shuffles: the CPU context must really run the rotation kernel.
  if (context(Kernels::cpu).caps().is_lavapipe()) {
    EXPECT_EQ(ops::gemm_kernel_name(context(Kernels::cpu)), "rotate");
  }
}

TEST_F(Gemm, SizesAndTransposes) {
  const int64_t sizes[][3] = {{1, 1, 1},
                              {13, 7, 29},
                              {1, 37, 1},
                              {65, 1, 130},
                              {8, 16, 16},
                              {17, 33, 5},
                              {40, 9, 64},
                              {129, 67, 257},
                              // Leading dimensions that are multiples of 4 take the packing's texel
                              // paths, with partial 8-row blocks (44, 36) and K padding (20 -> 32).
                              {44, 36, 20}};
  uint32_t seed = 1;
  for (const auto& s : sizes)
    for (int t = 0; t < 4; ++t) {
      Case c{s[0], s[1], s[2]};
      c.trans_a = t & 1;
      c.trans_b = t & 2;
      check_both(c, seed++);
    }
}

// Every tile the automatic choice can take (k-major and accumulator-major orders), forced, on shapes with
// partial row and column blocks and K padding, with the fused epilogue, plus a forced tile off the list.
TEST_F(Gemm, EveryRotationTile) {
  vk::Context& ctx = context(Kernels::cpu);
  if (ops::gemm_kernel_name(ctx) != "rotate") GTEST_SKIP() << "no rotation kernel on this device";
  std::vector<ops::GemmTile> tiles;
  for (const ops::GemmTileSpeed& s : ops::gemm_rotate_tiles()) tiles.push_back(s.tile);
  tiles.push_back({3, 3, 12});
  uint32_t seed = 300;
  for (const ops::GemmTile& tile : tiles) {
    SCOPED_TRACE(ops::gemm_describe(ctx, 77, 45, 37, ops::GemmPath::packed, tile));
    for (const auto& s : {std::array<int64_t, 3>{77, 45, 37}, {9, 70, 100}, {140, 33, 16}}) {
      Case c{s[0], s[1], s[2]};
      c.tile = tile;
      c.trans_b = seed % 2 == 1;
      c.beta = 0.5f;
      c.bias = true;
      c.act = Activation::relu;
      check_case(ctx, c, seed++);
    }
  }
  Case bad{8, 8, 8};
  bad.tile = {2, 0, 16};
  EXPECT_THROW(check_case(ctx, bad, 1), Error);
}

// The automatic choice: the widest tile where N fills it, narrower ones where its columns would be
// mostly padding.
TEST_F(Gemm, TileFollowsTheShape) {
  vk::Context& ctx = context(Kernels::cpu);
  if (ops::gemm_kernel_name(ctx) != "rotate") GTEST_SKIP() << "no rotation kernel on this device";
  EXPECT_NE(ops::gemm_describe(ctx, 1024, 1024, 1024).find("rotate 32x32"), std::string::npos);
  EXPECT_NE(ops::gemm_describe(ctx, 19200, 16, 288).find("x16 rows"), std::string::npos);
  EXPECT_NE(ops::gemm_describe(ctx, 19200, 8, 288).find("x8 rows"), std::string::npos);
}

TEST_F(Gemm, AlphaAndBetaReadC) {
  uint32_t seed = 100;
  for (const auto& s : {std::array<int64_t, 3>{1, 1, 1}, {13, 7, 29}, {70, 45, 33}})
    for (int t = 0; t < 4; ++t) {
      Case c{s[0], s[1], s[2]};
      c.trans_a = t & 1;
      c.trans_b = t & 2;
      c.alpha = -0.75f;
      c.beta = 1.25f;
      check_both(c, seed++);
    }
}

TEST_F(Gemm, BiasAndEachActivation) {
  uint32_t seed = 200;
  for (Activation act :
       {Activation::none, Activation::relu, Activation::relu6, Activation::sigmoid, Activation::tanh}) {
    // alpha = 2.5 spreads pre-activations over about [-10, 10], crossing relu6's upper knee too.
    Case c{37, 29, 19};
    c.alpha = 2.5f;
    c.beta = 0.5f;
    c.bias = true;
    c.act = act;
    c.trans_b = act == Activation::relu6;
    check_both(c, seed++);
  }
}

TEST_F(Gemm, BetaZeroDoesNotReadC) {
  for (int variant = 0; variant < 3; ++variant) {
    vk::Context& ctx = context(variant == 2 ? Kernels::gpu : Kernels::cpu);
    ops::GemmOptions go;
    go.path = variant == 1 ? ops::GemmPath::direct : ops::GemmPath::packed;
    SCOPED_TRACE(ops::gemm_kernel_name(ctx) + (variant == 1 ? " direct" : ""));
    const int64_t m = 11, n = 19, kk = 7;
    std::mt19937 rng(300);
    const auto a = random_vector(size_t(m * kk), rng), b = random_vector(size_t(kk * n), rng);
    Tensor ta = Tensor::from(ctx, {m, kk}, a, "a"), tb = Tensor::from(ctx, {kk, n}, b, "b");
    Tensor tc = Tensor::from(ctx, {m, n}, std::vector<float>(size_t(m * n), std::nanf("")), "c");
    vk::Recorder rec(ctx);
    ops::gemm(rec, ta, tb, tc, go);
    rec.submit_and_wait();
    const auto want = ref::gemm(m, n, kk, a, b, {}, {}, false, false, 1, 0, Activation::none);
    const auto got = tc.download<float>();
    for (size_t e = 0; e < got.size(); ++e) ASSERT_NEAR(got[e], want.c[e], 1e-5) << e;
  }
}

TEST_F(Gemm, ChunkedPackingAndSplitGrids) {
  // Packed chunks of 4 KiB force several row and column chunks (each 16-row block of K = 40 is 2.5 KiB).
  Case c{75, 50, 37};
  c.beta = 0.5f;
  c.bias = true;
  c.max_packed_bytes = 4096;
  for (int t = 0; t < 4; ++t) {
    c.trans_a = t & 1;
    c.trans_b = t & 2;
    check_case(context(Kernels::cpu), c, 400 + uint32_t(t));
  }
  // The same with 16-byte aligned leading dimensions (packing's texel paths) and chunks starting at
  // row or column 16, 32, ...
  Case v{76, 52, 40};
  v.max_packed_bytes = 4096;
  for (int t = 0; t < 4; ++t) {
    v.trans_a = t & 1;
    v.trans_b = t & 2;
    check_case(context(Kernels::cpu), v, 420 + uint32_t(t));
  }
  // Grids larger than a (tiny) workgroup-count limit are split with vkCmdDispatchBase.
  for (vk::KernelTarget kt : {vk::KernelTarget::cpu, vk::KernelTarget::gpu}) {
    vk::ContextOptions o;
    o.kernels = kt;
    o.workgroup_count_limit = 2;
    auto ctx = test::TestDevice::get().make_context(o);
    Case s{300, 150, 9};
    s.trans_b = true;
    check_case(*ctx, s, 410);
    if (kt == vk::KernelTarget::cpu) {
      s.path = ops::GemmPath::direct;  // a 2D grid of 5 x 10 workgroups, split too
      check_case(*ctx, s, 411);
    }
  }
}

// Where K is a multiple of the rotation kernel's k-unroll (8 or 16, by tile), an operand stored with k
// contiguous (A, or B stored N x K) and re-read by at most kUnpackedMaxReuse columns (rows) is read unpacked:
// odd M and N (partial 8-row blocks), every transpose, row and column chunks starting past 0 (rows past a
// chunk's end repeat its last row), alpha, beta and a bias; the profile shows which operands were packed (a
// k-strided one still is, by the transposing path where its leading dimension is a multiple of 4: 44 and 36).
TEST_F(Gemm, KContiguousOperandsAreReadUnpacked) {
  auto ctx = profiled_context(vk::KernelTarget::cpu);
  if (ops::gemm_kernel_name(*ctx) != "rotate") GTEST_SKIP() << "no rotation kernel on this device";
  struct Shape3 {
    int64_t m, n, k;
    uint64_t max_packed_bytes;
  };
  uint32_t seed = 700;
  // 16-row blocks of K = 32 are 2 KiB: 4 KiB chunks split 75 x 50 into 3 row and 2 column chunks.
  // 8 x 800 and 800 x 8: one operand re-read by more than kUnpackedMaxReuse tiles stays packed.
  static_assert(ops::kUnpackedMaxReuse < 800);
  for (const Shape3& s :
       {Shape3{37, 29, 48, 0}, Shape3{44, 36, 48, 0}, Shape3{1, 1, 16, 0}, Shape3{8, 800, 16, 0},
        Shape3{800, 8, 16, 0}, Shape3{75, 50, 32, 4096}, Shape3{76, 52, 32, 4096}})
    for (int t = 0; t < 4; ++t) {
      Case c{s.m, s.n, s.k};
      c.trans_a = t & 1;
      c.trans_b = t & 2;
      c.alpha = 0.5f;
      c.beta = -1.5f;
      c.bias = true;
      c.act = Activation::relu;
      c.max_packed_bytes = s.max_packed_bytes;
      ctx->profiler()->clear();
      check_case(*ctx, c, seed++);
      uint64_t packs = 0;
      for (const vk::ProfiledDispatch& d : ctx->profiler()->events()) packs += d.name == "gemm_pack";
      // Packed operands: A^T and B (k strided), and A or B^T re-read by more than kUnpackedMaxReuse
      // columns or rows; chunked runs pack them once per chunk.
      const uint64_t packed_operands = uint64_t(c.trans_a || c.n > ops::kUnpackedMaxReuse) +
                                       uint64_t(!c.trans_b || c.m > ops::kUnpackedMaxReuse);
      if (s.max_packed_bytes == 0)
        EXPECT_EQ(packs, packed_operands) << describe(c);
      else
        EXPECT_EQ(packs == 0, packed_operands == 0) << describe(c) << ": " << packs << " packs";
    }
}

// M, N and K multiples of 16 (and ld of 4): the packs' texel paths run unpadded, without selects or
// masks: A rows (k contiguous, N > kUnpackedMaxReuse), A^T and B (transposing), whole chunks of rows and
// columns; the profile shows that every pack took that path, and that a padded shape does not.
TEST_F(Gemm, UnpaddedPacks) {
  auto ctx = profiled_context(vk::KernelTarget::cpu);
  if (ops::gemm_kernel_name(*ctx) != "rotate") GTEST_SKIP() << "no rotation kernel on this device";
  struct Shape3 {
    int64_t m, n, k;
    uint64_t max_packed_bytes;
    bool unpadded;
  };
  uint32_t seed = 800;
  // 16-row blocks of K = 32 are 2 KiB: 4 KiB chunks of 32 rows or columns.
  static_assert(ops::kUnpackedMaxReuse < 800);
  for (const Shape3& s : {Shape3{16, 800, 32, 0, true}, Shape3{800, 16, 48, 0, true},
                          Shape3{96, 800, 32, 4096, true}, Shape3{44, 36, 20, 0, false}})
    for (int t = 0; t < 4; ++t) {
      Case c{s.m, s.n, s.k};
      c.trans_a = t & 1;
      c.trans_b = t & 2;
      c.beta = 0.5f;
      c.max_packed_bytes = s.max_packed_bytes;
      ctx->profiler()->clear();
      check_case(*ctx, c, seed++);
      uint64_t packs = 0, unpadded = 0;
      for (const vk::ProfiledDispatch& d : ctx->profiler()->events()) {
        packs += d.name == "gemm_pack";
        unpadded += d.name == "gemm_pack" && d.shape.find(" unpadded") != std::string::npos;
      }
      EXPECT_GE(packs, 1u) << describe(c);
      EXPECT_EQ(unpadded, s.unpadded ? packs : 0) << describe(c) << ": " << packs << " packs";
    }
}

TEST_F(Gemm, DeclaresFlopsAndBytes) {
  for (int variant = 0; variant < 3; ++variant) {
    auto ctx = profiled_context(variant == 2 ? vk::KernelTarget::gpu : vk::KernelTarget::cpu);
    const int64_t m = 9, n = 10, k = 11;
    Tensor a = Tensor::from(*ctx, {m, k}, std::vector<float>(size_t(m * k), 1.0f), "a");
    Tensor b = Tensor::from(*ctx, {k, n}, std::vector<float>(size_t(k * n), 2.0f), "b");
    Tensor c = Tensor::from(*ctx, {m, n}, std::vector<float>(size_t(m * n), 3.0f), "c");
    ops::GemmOptions g;
    g.path = variant == 1 ? ops::GemmPath::direct : ops::GemmPath::packed;
    g.beta = 1.0f;  // epilogue per element: alpha (1) + beta (2) + relu (1)
    g.activation = Activation::relu;
    vk::Recorder rec(*ctx);
    ops::gemm(rec, a, b, c, g);
    rec.submit_and_wait();
    for (float v : c.download<float>()) ASSERT_EQ(v, 2.0f * k + 3.0f);
    bool found = false;
    for (const vk::ProfileRow& row : ctx->profiler()->table())
      if (row.name == "gemm") {
        found = true;
        EXPECT_EQ(row.calls, 1u);
        EXPECT_DOUBLE_EQ(row.flops, 2.0 * m * n * k + 4.0 * m * n);
        EXPECT_DOUBLE_EQ(row.bytes, 4.0 * (m * k + k * n + 2 * m * n));
      }
    EXPECT_TRUE(found) << "no 'gemm' row in the profile";
  }
}

TEST_F(Gemm, KPastTheLoopLimitIsRefused) {
  // K / 16 k-steps past llvmpipe's 65535 loop iterations would silently truncate the sum: refused.
  for (Kernels k : {Kernels::cpu, Kernels::gpu}) {
    vk::Context& ctx = context(k);
    if (!ctx.caps().is_lavapipe()) continue;
    const int64_t kk = 1100000;
    Tensor a = Tensor::empty(ctx, {1, kk}, DType::f32, "a"), b = Tensor::empty(ctx, {kk, 1}, DType::f32, "b");
    Tensor c = Tensor::empty(ctx, {1, 1}, DType::f32, "c");
    vk::Recorder rec(ctx);
    EXPECT_THROW(ops::gemm(rec, a, b, c), Error) << ops::gemm_kernel_name(ctx);
  }
}

// The direct kernel's vec4 variant for each way of reading the operands (along k, or 4 rows of A / 4
// columns of B at one k; k stepped by 4 or by 1), with partial tiles where the layout allows them,
// alpha, beta and a bias; the profile shows the vec4 kernel ran.
TEST_F(Gemm, DirectVec4Layouts) {
  auto ctx = profiled_context(vk::KernelTarget::cpu);
  struct Layout {
    int64_t m, n, k;
    bool trans_a, trans_b;
  };
  uint32_t seed = 600;
  for (const Layout& l : {Layout{36, 44, 20, false, false}, Layout{36, 44, 20, true, false},
                          Layout{36, 44, 20, false, true}, Layout{36, 44, 20, true, true},
                          Layout{37, 45, 24, false, true},     // both along k, partial row and column tiles
                          Layout{36, 44, 19, true, false}}) {  // both along the tile: any K
    Case c{l.m, l.n, l.k, l.trans_a, l.trans_b, -0.75f, 1.25f, true};
    c.path = ops::GemmPath::direct;
    ctx->profiler()->clear();
    check_case(*ctx, c, seed++);
    int vec4 = 0;
    for (const vk::ProfiledDispatch& d : ctx->profiler()->events())
      vec4 += d.name == "gemm" && d.shape.find("vec4") != std::string::npos;
    EXPECT_EQ(vec4, 1) << describe(c);
  }
}

// `automatic` on the CPU context: small problems take one direct dispatch (up to kDirectGemmMaxFlops,
// or kDirectVec4GemmMaxFlops where both operands take vec4 loads), larger ones are packed; all agree
// with the reference. A forced direct path past the loop limit is refused.
TEST_F(Gemm, AutomaticPathChoosesByProblemSize) {
  auto ctx = profiled_context(vk::KernelTarget::cpu);
  if (ops::gemm_kernel_name(*ctx) != "rotate") GTEST_SKIP() << "no rotation kernel on this device";
  struct Expect {
    int64_t m, n, k;
    bool trans_a;
    bool direct, vec4;
  };
  // 2*M*N*K: 1.05e6 (the MLP's hidden layer, dW layout), 1.78e6 (odd: no vec4 loads), 4.2e6 (vec4),
  // 1.6e7 (too large for either).
  for (const Expect& e :
       {Expect{512, 32, 32, true, true, true}, Expect{97, 81, 113, false, false, false},
        Expect{128, 128, 128, false, true, true}, Expect{200, 200, 200, true, false, false}}) {
    Case c{e.m, e.n, e.k};
    c.path = ops::GemmPath::automatic;
    c.trans_a = e.trans_a;
    c.bias = true;
    c.act = Activation::relu;
    ctx->profiler()->clear();
    check_case(*ctx, c, 500);
    uint64_t packs = 0, kernels = 0, vec4 = 0;
    for (const vk::ProfiledDispatch& d : ctx->profiler()->events()) {
      if (d.name == "gemm_pack") ++packs;
      if (d.name == "gemm") ++kernels, vec4 += d.shape.find("vec4") != std::string::npos;
    }
    SCOPED_TRACE(describe(c));
    EXPECT_EQ(kernels, 1u);
    EXPECT_EQ(packs, e.direct ? 0u : 2u);
    EXPECT_EQ(vec4, e.vec4 ? 1u : 0u);
  }
  if (ctx->caps().is_lavapipe()) {
    const int64_t kk = 70000;  // K loop iterations per invocation past llvmpipe's 65535
    Tensor a = Tensor::empty(*ctx, {1, kk}, DType::f32, "a"),
           b = Tensor::empty(*ctx, {kk, 1}, DType::f32, "b");
    Tensor c = Tensor::empty(*ctx, {1, 1}, DType::f32, "c");
    ops::GemmOptions g;
    g.path = ops::GemmPath::direct;
    vk::Recorder rec(*ctx);
    EXPECT_THROW(ops::gemm(rec, a, b, c, g), Error);
  }
}

TEST_F(Gemm, WrongShapesThrow) {
  vk::Context& ctx = context(Kernels::cpu);
  Tensor a = Tensor::empty(ctx, {4, 5}, DType::f32, "a");
  Tensor b = Tensor::empty(ctx, {5, 6}, DType::f32, "b");
  Tensor c = Tensor::empty(ctx, {4, 6}, DType::f32, "c");
  vk::Recorder rec(ctx);
  EXPECT_NO_THROW(ops::gemm(rec, a, b, c));
  const Tensor b6 = Tensor::empty(ctx, {6, 6}, DType::f32, "b6");
  const Tensor c7 = Tensor::empty(ctx, {4, 7}, DType::f32, "c7");
  const Tensor c1d = Tensor::empty(ctx, {24}, DType::f32, "c1d");
  const Tensor ai = Tensor::empty(ctx, {4, 5}, DType::i32, "ai");
  const Tensor c0 = Tensor::empty(ctx, {4, 0}, DType::f32, "c0");
  const Tensor square = Tensor::empty(ctx, {5, 5}, DType::f32, "sq");
  ops::GemmOptions ta;
  ta.trans_a = true;
  ops::GemmOptions wrong_bias;
  wrong_bias.bias = Tensor::empty(ctx, {5}, DType::f32, "bias5");
  EXPECT_THROW(ops::gemm(rec, a, b, c, ta), Error);  // A^T is 5x4: K = 4 vs 5
  EXPECT_THROW(ops::gemm(rec, a, b6, c), Error);
  EXPECT_THROW(ops::gemm(rec, a, b, c7), Error);
  EXPECT_THROW(ops::gemm(rec, a, b, c1d), Error);
  EXPECT_THROW(ops::gemm(rec, ai, b, c), Error);
  EXPECT_THROW(ops::gemm(rec, a, b, c0), Error);
  EXPECT_THROW(ops::gemm(rec, a, b, c, wrong_bias), Error);
  EXPECT_THROW(ops::gemm(rec, square, square, square), Error);  // C aliases A and B
  try {
    ops::gemm(rec, a, b6, c);
    ADD_FAILURE() << "no error for mismatched inner dimensions";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("inner dimensions"), std::string::npos) << e.what();
  }
  rec.submit_and_wait();
}

}  // namespace
}  // namespace uniplane
