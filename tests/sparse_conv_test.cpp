// Sparse convolution (engine/ops/sparse_conv, shaders/sparse_conv/*) against the double references of
// tests/reference/sparse_conv on random sparse sets (random clusters with boundaries, plus isolated
// voxels whose only neighbour is themselves) and CPU-built kernel maps (tools/bench/sparse_map_cpu), for
// every kernel type: submanifold 3x3x3 and 1x1x1, strided 2x2x2 down, transposed 2x2x2 up (the down map
// swapped). Both formulations (CPU rotation kernel, GPU simple kernel) run on every case; the channel
// counts cover the rotation kernel's rgba32f (C % 4 == 0), rg32f (even C) and r32f (odd C) feature texels.
//
// Tolerances: forward and input gradient |err| <= 1e-5 * sqrt(terms) * max|ref| + 1e-5 |ref| (terms = K * Cin
// products of uniform(-1, 1) values, f32 accumulation); weight gradient the same with terms = n_out rows.
// Finite differences: central, h = 1e-6 on the double reference, tanh (smooth) and identity epilogues,
// compared to the shader gradients with 1e-5 * max|g| + 1e-4 |g|.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/nn/rng.h"
#include "engine/ops/sparse_conv.h"
#include "tests/reference/compare.h"
#include "tests/reference/linear.h"
#include "tests/reference/losses.h"
#include "tests/reference/sparse_conv.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"
#include "tools/bench/sparse_map_cpu.h"

namespace uniplane {
namespace {

using bench::CpuKernelMap;
using bench::VoxelCoord;
using ops::Activation;

enum class KernelType { sub3, sub1, down, up };
const char* kernel_name(KernelType t) {
  switch (t) {
    case KernelType::sub3:
      return "submanifold 3x3x3";
    case KernelType::sub1:
      return "submanifold 1x1x1";
    case KernelType::down:
      return "down 2x2x2";
    case KernelType::up:
      return "up 2x2x2";
  }
  return "?";
}

using test::max_abs;
using test::random_floats;
using test::widen;

// About n voxels at stride 2 (even coordinates): random blobs inside a 24^3 box (so blob boundaries and
// box boundaries occur), the last ~10% isolated far apart (no neighbour but themselves).
std::vector<VoxelCoord> random_voxels(nn::Rng& rng, int64_t n) {
  std::vector<VoxelCoord> v;
  const int64_t isolated = n / 10;
  while (int64_t(v.size()) < n - isolated) {
    const int cx = int(rng.below(12)), cy = int(rng.below(12)), cz = int(rng.below(12));
    const int len = 1 + int(rng.below(6));
    for (int t = 0; t < len && int64_t(v.size()) < n - isolated; ++t)
      v.push_back({2 * std::min(cx + int(rng.below(3)), 11), 2 * std::min(cy + t, 11),
                   2 * std::min(cz + int(rng.below(2)), 11)});
    v = bench::sort_unique(std::move(v));
  }
  for (int64_t t = 0; t < isolated; ++t) v.push_back({int32_t(100 + 10 * t), -50, int32_t(-8 * t)});
  return bench::sort_unique(std::move(v));
}

// The kernel map of one type on a random set of about n voxels.
CpuKernelMap make_map(nn::Rng& rng, KernelType type, int64_t n) {
  const auto coords = n == 0 ? std::vector<VoxelCoord>{} : random_voxels(rng, n);
  std::vector<VoxelCoord> coarse;
  switch (type) {
    case KernelType::sub3:
      return bench::submanifold_map(coords, 2, 3);
    case KernelType::sub1:
      return bench::submanifold_map(coords, 2, 1);
    case KernelType::down:
      return bench::downsample_map(coords, 2, coarse);
    case KernelType::up:
      return bench::transposed_map(bench::downsample_map(coords, 2, coarse));
  }
  return {};
}

ref::SparseConvShape shape_of(const CpuKernelMap& m, int64_t cin, int64_t cout) {
  return {m.n_in, m.n_out, cin, cout, m.kernel_volume};
}

class SparseConv : public test::VkTest {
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
  static std::vector<vk::Context*> contexts() { return {cpu_.get(), gpu_.get()}; }
  static inline std::unique_ptr<vk::Context> cpu_, gpu_;
};

struct Case {
  KernelType type;
  int64_t n, cin, cout;
};

// Forward (with bias and activations), input gradient and weight gradient against the references.
void check_case(vk::Context& ctx, const Case& c, uint64_t seed) {
  nn::Rng rng(seed);
  const CpuKernelMap m = make_map(rng, c.type, c.n);
  const ref::SparseConvShape s = shape_of(m, c.cin, c.cout);
  SCOPED_TRACE(std::string(kernel_name(c.type)) + " n_in " + std::to_string(s.n_in) + " n_out " +
               std::to_string(s.n_out) + " " + std::to_string(c.cin) + "->" + std::to_string(c.cout) +
               " kernel " + ops::sparse_conv_kernel_name(ctx));
  const auto xv = random_floats(rng, size_t(s.n_in * c.cin)),
             wv = random_floats(rng, size_t(s.kernel_volume * c.cin * c.cout)),
             bv = random_floats(rng, size_t(c.cout)), dzv = random_floats(rng, size_t(s.n_out * c.cout));
  const Tensor x = Tensor::from(ctx, {s.n_in, c.cin}, xv, "x"),
               w = Tensor::from(ctx, {s.kernel_volume, c.cin, c.cout}, wv, "w"),
               b = Tensor::from(ctx, {c.cout}, bv, "b"), dz = Tensor::from(ctx, {s.n_out, c.cout}, dzv, "dz");
  const Tensor nbr = Tensor::from(ctx, {s.kernel_volume, s.n_out}, m.nbr, "nbr"),
               nbr_t = Tensor::from(ctx, {s.kernel_volume, s.n_in}, m.nbr_t, "nbr_t");
  const double fwd_tol = 1e-5 * std::sqrt(double(s.kernel_volume * c.cin));
  for (Activation act : {Activation::none, Activation::relu, Activation::tanh}) {
    for (bool with_bias : {false, true}) {
      SCOPED_TRACE(std::string("forward ") + ops::activation_name(act) + (with_bias ? " bias" : ""));
      const Tensor y = Tensor::empty(ctx, {s.n_out, c.cout}, DType::f32, "y");
      vk::Recorder rec(ctx);
      ops::sparse_conv_forward(rec, x, w, with_bias ? b : Tensor(), nbr, act, y);
      rec.submit_and_wait();
      const auto want = ref::sparse_conv(s, widen(xv), widen(wv),
                                         with_bias ? widen(bv) : std::vector<double>{}, m.nbr, act);
      EXPECT_TRUE(ref::all_close(y.download<float>(), want, fwd_tol * std::max(1.0, max_abs(want)), 1e-5));
    }
  }
  {  // accumulate into y
    const auto y0 = random_floats(rng, size_t(s.n_out * c.cout));
    const Tensor y = Tensor::from(ctx, {s.n_out, c.cout}, y0, "y");
    vk::Recorder rec(ctx);
    ops::sparse_conv_forward(rec, x, w, b, nbr, Activation::none, y, true);
    rec.submit_and_wait();
    auto want = ref::sparse_conv(s, widen(xv), widen(wv), widen(bv), m.nbr, Activation::none);
    for (size_t i = 0; i < want.size(); ++i) want[i] += y0[i];
    EXPECT_TRUE(ref::all_close(y.download<float>(), want, fwd_tol * std::max(1.0, max_abs(want)), 1e-5))
        << "accumulate";
  }
  const auto dx_want = ref::sparse_conv_input_grad(s, widen(dzv), widen(wv), m.nbr);
  const auto dw_want = ref::sparse_conv_weight_grad(s, widen(xv), widen(dzv), m.nbr);
  const double bwd_tol = 1e-5 * std::sqrt(double(s.kernel_volume * c.cout));
  const double dw_tol = 1e-5 * std::sqrt(double(std::max<int64_t>(s.n_out, 1)));
  for (bool accumulate : {false, true}) {
    SCOPED_TRACE(accumulate ? "gradients accumulate" : "gradients overwrite");
    const auto dx0 = random_floats(rng, size_t(s.n_in * c.cin)), dw0 = random_floats(rng, wv.size());
    const Tensor dx =
        Tensor::from(ctx, {s.n_in, c.cin}, accumulate ? dx0 : std::vector<float>(dx0.size(), 9.0f), "dx");
    const Tensor dw = Tensor::from(ctx, {s.kernel_volume, c.cin, c.cout},
                                   accumulate ? dw0 : std::vector<float>(dw0.size(), 9.0f), "dw");
    vk::Recorder rec(ctx);
    ops::sparse_conv_input_grad(rec, dz, w, nbr_t, {dx, accumulate});
    ops::sparse_conv_weight_grad(rec, x, dz, nbr, {dw, accumulate});
    rec.submit_and_wait();
    auto dxw = dx_want, dww = dw_want;
    if (accumulate) {
      for (size_t i = 0; i < dxw.size(); ++i) dxw[i] += dx0[i];
      for (size_t i = 0; i < dww.size(); ++i) dww[i] += dw0[i];
    }
    EXPECT_TRUE(ref::all_close(dx.download<float>(), dxw, bwd_tol * std::max(1.0, max_abs(dxw)), 1e-5))
        << "dx";
    EXPECT_TRUE(ref::all_close(dw.download<float>(), dww, dw_tol * std::max(1.0, max_abs(dww)), 1e-5))
        << "dW";
  }
}

TEST_F(SparseConv, EveryKernelTypeMatchesReference) {
  uint64_t seed = 100;
  for (KernelType type : {KernelType::sub3, KernelType::sub1, KernelType::down, KernelType::up})
    for (const auto& [n, cin, cout] : {std::tuple<int64_t, int64_t, int64_t>{37, 3, 5},
                                       {1, 5, 17},
                                       {500, 17, 32},
                                       {113, 32, 32},
                                       {61, 6, 10}})
      for (vk::Context* ctx : contexts()) check_case(*ctx, {type, n, cin, cout}, ++seed);
}

// Several 512-row chunks of the weight gradient (partials added in chunk order), vec4 (Cin, Cout % 4 == 0)
// and Cout % 8 == 4 (the second dz texel of a tile lies past the row).
TEST_F(SparseConv, ManyRowsAndWideChannels) {
  for (vk::Context* ctx : contexts()) {
    check_case(*ctx, {KernelType::sub3, 1300, 32, 36}, 7);
    check_case(*ctx, {KernelType::sub3, 700, 64, 12}, 8);
  }
}

// The CPU weight gradient gathers each (offset, chunk of rows) segment into a bounded scratch buffer,
// batch after batch: wide channels and more than one chunk take several batches (the scratch reused), and
// channel counts that are not multiples of 16 take zero-padded tiles, odd and even ones r32f and rg32f rows.
// Against the reference on both kernel families, overwriting and accumulating.
TEST_F(SparseConv, WeightGradInBatches) {
  // n 0: a holed two-voxel-thick slab, more rows than one chunk (random_voxels' box holds fewer).
  std::vector<VoxelCoord> slab;
  for (int32_t z = 0; z < 2; ++z)
    for (int32_t y = 0; y < 24; ++y)
      for (int32_t x = 0; x < 64; ++x)
        if ((7 * x + 3 * y + z) % 5 != 0) slab.push_back({x, y, z});
  const CpuKernelMap slab_map = bench::submanifold_map(bench::sort_unique(slab), 1, 3);
  for (const auto& [n, cin, cout, seed] : {std::tuple<int64_t, int64_t, int64_t, uint64_t>{0, 128, 128, 41},
                                           {0, 4, 20, 42},
                                           {0, 98, 10, 44},
                                           {333, 44, 8, 43},
                                           {333, 7, 5, 45}}) {
    nn::Rng rng(seed);
    const CpuKernelMap m = n == 0 ? slab_map : make_map(rng, KernelType::sub3, n);
    const ref::SparseConvShape s = shape_of(m, cin, cout);
    const auto xv = random_floats(rng, size_t(s.n_in * cin)),
               dzv = random_floats(rng, size_t(s.n_out * cout));
    const auto dw0 = random_floats(rng, size_t(27 * cin * cout));
    const auto want = ref::sparse_conv_weight_grad(s, widen(xv), widen(dzv), m.nbr);
    const double tol = 1e-5 * std::sqrt(double(s.n_out));
    for (vk::Context* ctx : contexts())
      for (bool accumulate : {false, true}) {
        SCOPED_TRACE(std::to_string(m.n_out) + " rows " + std::to_string(cin) + "x" + std::to_string(cout) +
                     (accumulate ? " accumulate " : " ") + ops::sparse_conv_kernel_name(*ctx));
        const Tensor x = Tensor::from(*ctx, {s.n_in, cin}, xv, "x"),
                     dz = Tensor::from(*ctx, {s.n_out, cout}, dzv, "dz"),
                     nbr = Tensor::from(*ctx, {27, s.n_out}, m.nbr, "nbr"),
                     dw = Tensor::from(*ctx, {27, cin, cout}, dw0, "dw");
        vk::Recorder rec(*ctx);
        ops::sparse_conv_weight_grad(rec, x, dz, nbr, {dw, accumulate});
        rec.submit_and_wait();
        auto w = want;
        if (accumulate)
          for (size_t i = 0; i < w.size(); ++i) w[i] += dw0[i];
        EXPECT_TRUE(ref::all_close(dw.download<float>(), w, tol * std::max(1.0, max_abs(w)), 1e-5));
      }
  }
}

TEST_F(SparseConv, EmptyInput) {
  for (vk::Context* ctx : contexts()) {
    for (KernelType type : {KernelType::sub3, KernelType::down}) {
      nn::Rng rng(3);
      const CpuKernelMap m = make_map(rng, type, 0);
      ASSERT_EQ(m.n_in, 0);
      ASSERT_EQ(m.n_out, 0);
      const int64_t kv = m.kernel_volume, cin = 5, cout = 3;
      const Tensor x = Tensor::empty(*ctx, {0, cin}), y = Tensor::empty(*ctx, {0, cout}),
                   dy = Tensor::empty(*ctx, {0, cout}), dz = Tensor::empty(*ctx, {0, cout}),
                   dx = Tensor::empty(*ctx, {0, cin});
      const Tensor w = Tensor::from(*ctx, {kv, cin, cout}, std::vector<float>(size_t(kv * cin * cout), 1.0f));
      const Tensor nbr = Tensor::empty(*ctx, {kv, 0}, DType::i32),
                   nbr_t = Tensor::empty(*ctx, {kv, 0}, DType::i32);
      const Tensor b = Tensor::from(*ctx, {cout}, std::vector<float>(size_t(cout), 1.0f));
      const Tensor dw =
          Tensor::from(*ctx, {kv, cin, cout}, std::vector<float>(size_t(kv * cin * cout), 5.0f));
      const Tensor db = Tensor::from(*ctx, {cout}, std::vector<float>(size_t(cout), 5.0f));
      vk::Recorder rec(*ctx);
      ops::sparse_conv_forward(rec, x, w, b, nbr, Activation::relu, y);
      ops::sparse_conv_backward(rec, x, w, nbr, nbr_t, Activation::relu, y, dy, dz,
                                {{dx, false}, {dw, false}, {db, false}});
      rec.submit_and_wait();
      for (float v : dw.download<float>()) EXPECT_EQ(v, 0.0f);
      for (float v : db.download<float>()) EXPECT_EQ(v, 0.0f);
    }
  }
}

// No input rows at all but output rows (every map entry -1): y = act(bias), dW = 0, db = sum of dz.
TEST_F(SparseConv, NoInputRows) {
  for (vk::Context* ctx : contexts()) {
    const int64_t n_out = 21, cin = 8, cout = 4;
    const std::vector<float> bv{0.5f, -1.0f, 2.0f, 0.0f};
    const Tensor x = Tensor::empty(*ctx, {0, cin}),
                 w = Tensor::from(*ctx, {27, cin, cout}, std::vector<float>(27 * cin * cout, 1.0f));
    const Tensor b = Tensor::from(*ctx, {cout}, bv);
    const Tensor nbr = Tensor::from(*ctx, {27, n_out}, std::vector<int32_t>(27 * n_out, -1)),
                 nbr_t = Tensor::empty(*ctx, {27, 0}, DType::i32);
    const Tensor y = Tensor::empty(*ctx, {n_out, cout}),
                 dy = Tensor::from(*ctx, {n_out, cout}, std::vector<float>(n_out * cout, 1.0f));
    const Tensor dz = Tensor::empty(*ctx, {n_out, cout}), dx = Tensor::empty(*ctx, {0, cin});
    const Tensor dw = Tensor::from(*ctx, {27, cin, cout}, std::vector<float>(27 * cin * cout, 3.0f)),
                 db = Tensor::empty(*ctx, {cout});
    vk::Recorder rec(*ctx);
    ops::sparse_conv_forward(rec, x, w, b, nbr, Activation::relu, y);
    ops::sparse_conv_backward(rec, x, w, nbr, nbr_t, Activation::none, y, dy, dz,
                              {{dx, false}, {dw, false}, {db, false}});
    rec.submit_and_wait();
    const auto yg = y.download<float>();
    for (int64_t i = 0; i < n_out; ++i)
      for (int64_t o = 0; o < cout; ++o) EXPECT_EQ(yg[size_t(i * cout + o)], std::max(bv[size_t(o)], 0.0f));
    for (float v : dw.download<float>()) EXPECT_EQ(v, 0.0f);
    for (float v : db.download<float>()) EXPECT_FLOAT_EQ(v, float(n_out));
  }
}

// Rows with no neighbour at all (every offset -1: output is act(bias), the input gets no gradient):
// a 3x3x3 map with random entries removed, from both nbr and nbr_t.
TEST_F(SparseConv, RowsWithoutNeighbours) {
  for (vk::Context* ctx : contexts()) {
    nn::Rng rng(11);
    CpuKernelMap m = make_map(rng, KernelType::sub3, 90);
    for (int64_t i = 0; i < m.n_out; ++i) {
      const bool drop_all = i % 5 == 0;
      for (int k = 0; k < m.kernel_volume; ++k) {
        int32_t& j = m.nbr[size_t(k * m.n_out + i)];
        if (j >= 0 && (drop_all || rng.below(3) == 0)) {
          m.nbr_t[size_t(k * m.n_in + j)] = -1;
          j = -1;
        }
      }
    }
    const ref::SparseConvShape s = shape_of(m, 8, 5);
    const auto xv = random_floats(rng, size_t(s.n_in * 8)), wv = random_floats(rng, size_t(27 * 8 * 5)),
               bv = random_floats(rng, 5), dzv = random_floats(rng, size_t(s.n_out * 5));
    const Tensor x = Tensor::from(*ctx, {s.n_in, 8}, xv), w = Tensor::from(*ctx, {27, 8, 5}, wv),
                 b = Tensor::from(*ctx, {5}, bv), dz = Tensor::from(*ctx, {s.n_out, 5}, dzv);
    const Tensor nbr = Tensor::from(*ctx, {27, s.n_out}, m.nbr),
                 nbr_t = Tensor::from(*ctx, {27, s.n_in}, m.nbr_t);
    const Tensor y = Tensor::empty(*ctx, {s.n_out, 5}), dx = Tensor::empty(*ctx, {s.n_in, 8});
    vk::Recorder rec(*ctx);
    ops::sparse_conv_forward(rec, x, w, b, nbr, Activation::sigmoid, y);
    ops::sparse_conv_input_grad(rec, dz, w, nbr_t, {dx, false});
    rec.submit_and_wait();
    const auto yw = ref::sparse_conv(s, widen(xv), widen(wv), widen(bv), m.nbr, Activation::sigmoid);
    const auto yg = y.download<float>();
    EXPECT_TRUE(ref::all_close(yg, yw, 1e-5, 1e-5));
    for (int64_t i = 0; i < s.n_out; i += 5)
      for (int64_t o = 0; o < 5; ++o)
        EXPECT_FLOAT_EQ(yg[size_t(i * 5 + o)], float(ref::activation(bv[size_t(o)], Activation::sigmoid)));
    EXPECT_TRUE(ref::all_close(dx.download<float>(),
                               ref::sparse_conv_input_grad(s, widen(dzv), widen(wv), m.nbr), 1e-5, 1e-5));
  }
}

// The transposed (up) convolution straight from the coordinates: fine voxel j gets its parent's features
// times W[k], k its child offset in the parent's 2x2x2 cell; no map involved in the expectation.
TEST_F(SparseConv, TransposedConvFromCoordinates) {
  for (vk::Context* ctx : contexts()) {
    nn::Rng rng(21);
    const auto fine = random_voxels(rng, 200);
    std::vector<VoxelCoord> coarse;
    const CpuKernelMap down = bench::downsample_map(fine, 2, coarse);
    const CpuKernelMap up = bench::transposed_map(down);
    const int64_t cin = 6, cout = 9;
    const auto xv = random_floats(rng, coarse.size() * cin), wv = random_floats(rng, size_t(8 * cin * cout));
    const Tensor x = Tensor::from(*ctx, {int64_t(coarse.size()), cin}, xv),
                 w = Tensor::from(*ctx, {8, cin, cout}, wv);
    const Tensor nbr = Tensor::from(*ctx, {8, int64_t(fine.size())}, up.nbr);
    const Tensor y = Tensor::empty(*ctx, {int64_t(fine.size()), cout});
    vk::Recorder rec(*ctx);
    ops::sparse_conv_forward(rec, x, w, Tensor(), nbr, Activation::none, y);
    rec.submit_and_wait();
    std::vector<double> want(fine.size() * cout, 0.0);
    // Parents by floor division (coordinates may be negative).
    const auto parent = [](int32_t v) { return int32_t(std::floor(double(v) / 4.0) * 4); };
    for (size_t j = 0; j < fine.size(); ++j) {
      const VoxelCoord p{parent(fine[j].x), parent(fine[j].y), parent(fine[j].z)};
      const auto it = std::lower_bound(coarse.begin(), coarse.end(), p);
      ASSERT_TRUE(it != coarse.end() && *it == p);
      const size_t pi = size_t(it - coarse.begin());
      const int k = (fine[j].x - p.x) / 2 + 2 * ((fine[j].y - p.y) / 2) + 4 * ((fine[j].z - p.z) / 2);
      for (int64_t c = 0; c < cin; ++c)
        for (int64_t o = 0; o < cout; ++o)
          want[j * cout + size_t(o)] +=
              double(xv[pi * cin + size_t(c)]) * wv[size_t((k * cin + c) * cout + o)];
    }
    EXPECT_TRUE(ref::all_close(y.download<float>(), want, 1e-5, 1e-5));
  }
}

// Gradients of L = sum(R * y) for x, W and the bias through sparse_conv_backward against central finite
// differences of the double forward; every element, submanifold and up maps, tanh and identity.
TEST_F(SparseConv, GradientsMatchFiniteDifferences) {
  uint64_t seed = 40;
  for (vk::Context* ctx : contexts())
    for (KernelType type : {KernelType::sub3, KernelType::up})
      for (Activation act : {Activation::tanh, Activation::none}) {
        nn::Rng rng(++seed);
        const CpuKernelMap m = make_map(rng, type, 29);
        const int64_t cin = 3, cout = 5;
        const ref::SparseConvShape s = shape_of(m, cin, cout);
        SCOPED_TRACE(std::string(kernel_name(type)) + " " + ops::activation_name(act) + " " +
                     ops::sparse_conv_kernel_name(*ctx));
        const auto xv = random_floats(rng, size_t(s.n_in * cin)),
                   wv = random_floats(rng, size_t(s.kernel_volume * cin * cout), -0.5, 0.5),
                   bv = random_floats(rng, size_t(cout)), rv = random_floats(rng, size_t(s.n_out * cout));
        const Tensor x = Tensor::from(*ctx, {s.n_in, cin}, xv),
                     w = Tensor::from(*ctx, {s.kernel_volume, cin, cout}, wv),
                     b = Tensor::from(*ctx, {cout}, bv), dy = Tensor::from(*ctx, {s.n_out, cout}, rv);
        const Tensor nbr = Tensor::from(*ctx, {s.kernel_volume, s.n_out}, m.nbr),
                     nbr_t = Tensor::from(*ctx, {s.kernel_volume, s.n_in}, m.nbr_t);
        const Tensor y = Tensor::empty(*ctx, {s.n_out, cout}), dz = Tensor::empty(*ctx, {s.n_out, cout}),
                     dx = Tensor::empty(*ctx, {s.n_in, cin}),
                     dw = Tensor::empty(*ctx, {s.kernel_volume, cin, cout}), db = Tensor::empty(*ctx, {cout});
        vk::Recorder rec(*ctx);
        ops::sparse_conv_forward(rec, x, w, b, nbr, act, y);
        ops::sparse_conv_backward(rec, x, w, nbr, nbr_t, act, y, dy, dz,
                                  {{dx, false}, {dw, false}, {db, false}});
        rec.submit_and_wait();
        auto xd = widen(xv), wd = widen(wv), bd = widen(bv);
        const auto loss = [&] {
          const auto yy = ref::sparse_conv(s, xd, wd, bd, m.nbr, act);
          double l = 0;
          for (size_t i = 0; i < yy.size(); ++i) l += rv[i] * yy[i];
          return l;
        };
        const auto fd = [&](std::vector<double>& p) {
          return ref::central_difference_in_place(p, 1e-6, loss);
        };
        const auto gx = fd(xd), gw = fd(wd), gb = fd(bd);
        EXPECT_TRUE(ref::all_close(dx.download<float>(), gx, 1e-5 * max_abs(gx), 1e-4)) << "dx";
        EXPECT_TRUE(ref::all_close(dw.download<float>(), gw, 1e-5 * max_abs(gw), 1e-4)) << "dW";
        EXPECT_TRUE(ref::all_close(db.download<float>(), gb, 1e-5 * max_abs(gb), 1e-4)) << "db";
      }
}

// The weight gradient is bitwise reproducible (fixed chunks, fixed summation order).
TEST_F(SparseConv, WeightGradIsDeterministic) {
  vk::Context& ctx = *cpu_;
  nn::Rng rng(5);
  const CpuKernelMap m = make_map(rng, KernelType::sub3, 1200);
  const int64_t cin = 16, cout = 16;
  const Tensor x = Tensor::from(ctx, {m.n_in, cin}, random_floats(rng, size_t(m.n_in * cin)));
  const Tensor dz = Tensor::from(ctx, {m.n_out, cout}, random_floats(rng, size_t(m.n_out * cout)));
  const Tensor nbr = Tensor::from(ctx, {27, m.n_out}, m.nbr);
  std::vector<float> first;
  for (int run = 0; run < 2; ++run) {
    const Tensor dw = Tensor::empty(ctx, {27, cin, cout});
    vk::Recorder rec(ctx);
    ops::sparse_conv_weight_grad(rec, x, dz, nbr, {dw, false});
    rec.submit_and_wait();
    const auto got = dw.download<float>();
    if (run == 0)
      first = got;
    else
      EXPECT_TRUE(std::equal(first.begin(), first.end(), got.begin()));
  }
}

TEST_F(SparseConv, RejectsBadShapes) {
  vk::Context& c = ctx();
  const Tensor x = Tensor::empty(c, {4, 3}), w = Tensor::empty(c, {27, 3, 5}), y = Tensor::empty(c, {4, 5});
  const Tensor nbr_bad = Tensor::empty(c, {8, 4}, DType::i32), nbr_f = Tensor::empty(c, {27, 4});
  vk::Recorder rec(c);
  EXPECT_THROW(ops::sparse_conv_forward(rec, x, w, Tensor(), nbr_bad, Activation::none, y), Error);
  EXPECT_THROW(ops::sparse_conv_forward(rec, x, w, Tensor(), nbr_f, Activation::none, y), Error);
  EXPECT_THROW(ops::sparse_conv_forward(rec, x, Tensor::empty(c, {27, 4, 5}), Tensor(),
                                        Tensor::empty(c, {27, 4}, DType::i32), Activation::none, y),
               Error);
}

}  // namespace
}  // namespace uniplane
