// conv2d (engine/ops/conv2d, shaders/conv2d/*): every scheme (gemm, im2col+gemm, depthwise, direct)
// forward against the double reference (tests/reference/conv2d), on odd sizes, batch 2, stride 1 and 2,
// with and without bias, every activation; the im2col scheme also split into several row chunks.
//
// Backward (dx, dW, db through the activation) against central finite differences of the double
// reference loss L = sum(r * y) (r random, so dy = r), on every scheme, overwrite and accumulate, and
// bit-identical on a second run (no atomics).
//
// On lavapipe the automatic dense scheme is implicit-gemm; im2col+gemm runs forced.
// nn::conv2d on the tape: a dense 3x3 stride-2 -> depthwise 3x3 -> 1x1 chain with an MSE loss, every
// parameter's and the input's gradient against central differences of the double chain.
//
// Tolerances: forward 3e-5 + 1e-5 |y| (f32 sums of <= 75 products of values <= 1 in magnitude);
// gradients 2e-5 max|g| + 1e-4 |g|. The finite differences use h = 1e-6 on the double reference; inputs
// are drawn so that no ReLU/ReLU6 input lies within 1e-4 of a kink (checked: a step of h moves a
// pre-activation by <= 1e-6 * |w| <= 1e-6).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "engine/nn/functional_conv2d.h"
#include "engine/nn/functional_losses.h"
#include "engine/nn/rng.h"
#include "engine/ops/conv2d.h"
#include "engine/ops/gemm.h"
#include "tests/reference/compare.h"
#include "tests/reference/conv2d.h"
#include "tests/reference/losses.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using ops::Activation;

struct Case {
  ref::Conv2dShape s;
  bool bias = true;
  uint64_t max_patch_bytes = 0;
  std::string expect_scheme;
  bool force = false;  // run expect_scheme instead of the automatic choice
};

std::string describe(const Case& c) {
  const auto& s = c.s;
  return std::to_string(s.n) + "x" + std::to_string(s.h) + "x" + std::to_string(s.w) + "x" +
         std::to_string(s.cin) + "->" + std::to_string(s.cout) + " k" + std::to_string(s.k) + " s" +
         std::to_string(s.stride) + " p" + std::to_string(s.pad) + " g" + std::to_string(s.groups) + " " +
         ops::activation_name(s.act) + (c.bias ? " bias" : "") + (c.max_patch_bytes ? " chunked" : "") +
         (c.force ? " forced " + c.expect_scheme : "");
}

std::vector<float> random_floats(nn::Rng& rng, size_t n, double lo, double hi) {
  std::vector<float> v(n);
  for (float& x : v) x = float(rng.uniform(lo, hi));
  return v;
}
std::vector<double> widen(const std::vector<float>& v) {
  return {v.begin(), v.end()};
}

// The scheme a case runs: "dense" is the automatic choice for groups 1 (implicit-gemm where the GEMM
// packs operands, i.e. on CPU devices, im2col+gemm elsewhere).
std::string scheme_of(vk::Context& ctx, const Case& c) {
  if (c.expect_scheme != "dense") return c.expect_scheme;
  return ops::gemm_accepts_packed_a(ctx, c.s.k * c.s.k * c.s.cin) ? "implicit-gemm" : "im2col+gemm";
}

ops::Conv2dParams params_of(const Case& c) {
  ops::Conv2dParams p;
  p.kernel = c.s.k;
  p.stride = c.s.stride;
  p.padding = c.s.pad;
  p.groups = c.s.groups;
  p.activation = c.s.act;
  p.max_patch_bytes = c.max_patch_bytes;
  if (c.force) p.scheme = c.expect_scheme;
  return p;
}

ref::Conv2dShape shape(int64_t n, int64_t h, int64_t w, int64_t cin, int64_t cout, int64_t k, int64_t stride,
                       int64_t pad, int64_t groups, Activation act) {
  ref::Conv2dShape s;
  s.n = n, s.h = h, s.w = w, s.cin = cin, s.cout = cout, s.k = k, s.stride = stride, s.pad = pad;
  s.groups = groups, s.act = act;
  return s;
}

std::vector<Case> forward_cases() {
  return {
      {shape(2, 7, 9, 5, 6, 3, 1, 1, 1, Activation::relu), true, 0, "dense"},
      {shape(2, 7, 9, 8, 12, 3, 2, 1, 1, Activation::tanh), true, 0, "dense"},
      {shape(1, 9, 7, 3, 4, 5, 2, 2, 1, Activation::none), false, 0, "dense"},
      {shape(2, 7, 9, 5, 6, 3, 1, 1, 1, Activation::relu), true, 0, "im2col+gemm", true},
      {shape(2, 7, 9, 8, 12, 3, 2, 1, 1, Activation::tanh), true, 0, "im2col+gemm", true},
      {shape(2, 13, 11, 4, 5, 3, 1, 1, 1, Activation::sigmoid), true, 64 * 36 * 4, "im2col+gemm", true},
      {shape(2, 13, 11, 4, 5, 3, 1, 1, 1, Activation::sigmoid), true, 64 * 48 * 4, "dense"},
      {shape(2, 7, 9, 12, 7, 1, 1, 0, 1, Activation::relu6), true, 0, "gemm"},
      {shape(2, 7, 9, 5, 3, 1, 2, 0, 1, Activation::none), true, 0, "dense"},
      {shape(2, 7, 9, 8, 8, 3, 1, 1, 8, Activation::relu6), true, 0, "depthwise"},
      {shape(2, 9, 7, 5, 5, 5, 2, 2, 5, Activation::relu), true, 0, "depthwise"},
      {shape(1, 7, 9, 12, 12, 3, 2, 1, 12, Activation::none), false, 0, "depthwise"},
      {shape(2, 7, 9, 6, 4, 3, 1, 1, 2, Activation::sigmoid), true, 0, "direct"},
      {shape(1, 8, 5, 6, 9, 3, 2, 0, 3, Activation::tanh), false, 0, "direct"},
      {shape(2, 7, 9, 5, 6, 3, 2, 1, 1, Activation::relu), true, 0, "direct", true},  // dense, forced
      {shape(2, 7, 9, 8, 8, 3, 1, 1, 8, Activation::tanh), true, 0, "direct", true},  // depthwise, forced
  };
}

class Conv2d : public test::VkTest {};

TEST_F(Conv2d, ForwardMatchesReference) {
  nn::Rng rng(11);
  for (const Case& c : forward_cases()) {
    SCOPED_TRACE(describe(c));
    const auto& s = c.s;
    const ops::Conv2dParams p = params_of(c);
    ASSERT_EQ(ops::conv2d_scheme(ctx(), p, s.cin, s.cout), scheme_of(ctx(), c));
    const auto xv = random_floats(rng, size_t(s.n * s.h * s.w * s.cin), -1, 1);
    const auto wv = random_floats(rng, size_t(s.cout * s.k * s.k * (s.cin / s.groups)), -1, 1);
    const auto bv = c.bias ? random_floats(rng, size_t(s.cout), -1, 1) : std::vector<float>{};
    const Tensor x = Tensor::from(ctx(), {s.n, s.h, s.w, s.cin}, xv, "x");
    const Tensor w = Tensor::from(ctx(), {s.cout, s.k, s.k, s.cin / s.groups}, wv, "w");
    const Tensor b = c.bias ? Tensor::from(ctx(), {s.cout}, bv, "b") : Tensor();
    const Tensor y = Tensor::empty(ctx(), {s.n, s.ho(), s.wo(), s.cout}, DType::f32, "y");
    vk::Recorder rec(ctx());
    ops::conv2d_forward(rec, x, w, b, p, y);
    rec.submit_and_wait();
    EXPECT_TRUE(
        ref::all_close(y.download<float>(), ref::conv2d(s, widen(xv), widen(wv), widen(bv)), 3e-5, 1e-5));
  }
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// Central differences of L(v) = sum(r * f(v)) for every element of v.
template <typename F>
std::vector<double> finite_differences(std::vector<double> v, const std::vector<double>& r, F&& f) {
  const double h = 1e-6;
  std::vector<double> g(v.size());
  auto loss = [&] {
    const auto y = f(v);
    double l = 0;
    for (size_t i = 0; i < y.size(); ++i) l += r[i] * y[i];
    return l;
  };
  for (size_t i = 0; i < v.size(); ++i) {
    const double keep = v[i];
    v[i] = keep + h;
    const double lp = loss();
    v[i] = keep - h;
    const double lm = loss();
    v[i] = keep;
    g[i] = (lp - lm) / (2 * h);
  }
  return g;
}

bool near_kink(const std::vector<double>& z, Activation act) {
  if (act != Activation::relu && act != Activation::relu6) return false;
  for (double v : z)
    if (std::abs(v) < 1e-4 || (act == Activation::relu6 && std::abs(v - 6.0) < 1e-4)) return true;
  return false;
}

std::vector<Case> backward_cases() {
  return {
      {shape(2, 7, 9, 3, 5, 3, 1, 1, 1, Activation::relu), true, 0, "dense"},
      {shape(2, 7, 9, 4, 6, 3, 2, 1, 1, Activation::tanh), true, 0, "dense"},
      {shape(1, 9, 7, 3, 2, 5, 2, 2, 1, Activation::none), false, 0, "dense"},
      {shape(2, 7, 9, 4, 6, 3, 2, 1, 1, Activation::tanh), true, 0, "im2col+gemm", true},
      {shape(2, 7, 9, 4, 8, 3, 1, 1, 1, Activation::relu6), true, 0, "dense"},  // dx: 4-channel dz fetches
      {shape(1, 9, 7, 3, 4, 5, 1, 2, 1, Activation::tanh), true, 0, "dense"},
      {shape(2, 7, 9, 3, 4, 3, 1, 0, 1, Activation::none), false, 0, "dense"},
      {shape(2, 7, 9, 3, 5, 3, 1, 1, 1, Activation::relu), true, 0, "im2col+gemm", true},
      {shape(2, 7, 9, 5, 3, 1, 1, 0, 1, Activation::sigmoid), true, 0, "gemm"},
      {shape(2, 9, 7, 5, 5, 5, 2, 2, 5, Activation::relu6), true, 0, "depthwise"},
      {shape(2, 13, 11, 8, 8, 3, 1, 1, 8, Activation::relu), true, 0, "depthwise"},
      {shape(1, 2, 9, 4, 4, 3, 2, 1, 4, Activation::tanh), true, 0, "depthwise"},       // one output row
      {shape(2, 13, 11, 8, 8, 3, 1, 1, 8, Activation::relu), true, 0, "direct", true},  // 2 dW chunks
      {shape(2, 7, 9, 4, 6, 3, 2, 1, 2, Activation::none), true, 0, "direct"},
      {shape(2, 7, 9, 4, 5, 3, 2, 1, 1, Activation::relu), true, 0, "direct", true},  // dense, forced
  };
}

TEST_F(Conv2d, BackwardMatchesFiniteDifferences) {
  nn::Rng rng(12);
  for (const Case& c : backward_cases()) {
    for (bool accumulate : {false, true}) {
      SCOPED_TRACE(describe(c) + (accumulate ? " accumulate" : " overwrite"));
      const auto& s = c.s;
      const ops::Conv2dParams p = params_of(c);
      ASSERT_EQ(ops::conv2d_scheme(ctx(), p, s.cin, s.cout), scheme_of(ctx(), c));
      // ReLU6 inputs spread past 6 so both kinks are exercised.
      const double xr = s.act == Activation::relu6 ? 3.0 : 1.0;
      std::vector<float> xv, wv, bv;
      for (int attempt = 0;; ++attempt) {
        ASSERT_LT(attempt, 20) << "no draw keeps the activation inputs off the kinks";
        xv = random_floats(rng, size_t(s.n * s.h * s.w * s.cin), -xr, xr);
        wv = random_floats(rng, size_t(s.cout * s.k * s.k * (s.cin / s.groups)), -1, 1);
        bv = c.bias ? random_floats(rng, size_t(s.cout), -1, 1) : std::vector<float>{};
        if (!near_kink(ref::conv2d_linear(s, widen(xv), widen(wv), widen(bv)), s.act)) break;
      }
      const auto rv = random_floats(rng, size_t(s.n * s.ho() * s.wo() * s.cout), -1, 1);
      const auto xd = widen(xv), wd = widen(wv), bd = widen(bv), rd = widen(rv);
      const auto fdx = finite_differences(xd, rd, [&](const auto& v) { return ref::conv2d(s, v, wd, bd); });
      const auto fdw = finite_differences(wd, rd, [&](const auto& v) { return ref::conv2d(s, xd, v, bd); });
      const auto fdb = finite_differences(bd, rd, [&](const auto& v) { return ref::conv2d(s, xd, wd, v); });

      const Tensor x = Tensor::from(ctx(), {s.n, s.h, s.w, s.cin}, xv, "x");
      const Tensor w = Tensor::from(ctx(), {s.cout, s.k, s.k, s.cin / s.groups}, wv, "w");
      const Tensor b = c.bias ? Tensor::from(ctx(), {s.cout}, bv, "b") : Tensor();
      const Tensor y = Tensor::empty(ctx(), {s.n, s.ho(), s.wo(), s.cout}, DType::f32, "y");
      const Tensor dy = Tensor::from(ctx(), y.shape(), rv, "dy");
      const float base = accumulate ? 0.5f : 0.0f;
      auto run = [&] {
        const Tensor dx = Tensor::from(ctx(), x.shape(), std::vector<float>(size_t(x.numel()), base), "dx");
        const Tensor dw = Tensor::from(ctx(), w.shape(), std::vector<float>(size_t(w.numel()), base), "dw");
        const Tensor db =
            c.bias ? Tensor::from(ctx(), {s.cout}, std::vector<float>(size_t(s.cout), base), "db") : Tensor();
        vk::Recorder rec(ctx());
        ops::conv2d_forward(rec, x, w, b, p, y);
        ops::conv2d_backward(rec, x, w, p, y, dy, {{dx, accumulate}, {dw, accumulate}, {db, accumulate}});
        rec.submit_and_wait();
        return std::array<std::vector<float>, 3>{dx.download<float>(), dw.download<float>(),
                                                 c.bias ? db.download<float>() : std::vector<float>{}};
      };
      const auto got = run();
      const std::array<const std::vector<double>*, 3> want{&fdx, &fdw, &fdb};
      const char* names[] = {"dx", "dw", "db"};
      for (int i = 0; i < 3; ++i) {
        SCOPED_TRACE(names[i]);
        std::vector<double> expect = *want[i];
        for (double& v : expect) v += base;
        EXPECT_TRUE(ref::all_close(got[size_t(i)], expect, 2e-5 * max_abs(*want[i]), 1e-4));
      }
      const auto again = run();
      for (int i = 0; i < 3; ++i)
        EXPECT_EQ(got[size_t(i)], again[size_t(i)]) << names[i] << " is not deterministic";
    }
  }
}

// The chain's three layers: dense 3x3 stride 2 (im2col+gemm), depthwise 3x3 (depthwise), 1x1 (gemm).
struct Chain {
  std::vector<ref::Conv2dShape> layers;
  // Output of every layer, pre-activations of every layer.
  std::vector<double> run(const std::vector<std::vector<double>>& w,
                          const std::vector<std::vector<double>>& b, const std::vector<double>& x,
                          std::vector<std::vector<double>>* pre = nullptr) const {
    std::vector<double> v = x;
    for (size_t i = 0; i < layers.size(); ++i) {
      if (pre) pre->push_back(ref::conv2d_linear(layers[i], v, w[i], b[i]));
      v = ref::conv2d(layers[i], v, w[i], b[i]);
    }
    return v;
  }
};

TEST_F(Conv2d, TapeChainMatchesFiniteDifferences) {
  Chain chain;
  chain.layers = {shape(2, 9, 7, 4, 8, 3, 2, 1, 1, Activation::relu),
                  shape(2, 5, 4, 8, 8, 3, 1, 1, 8, Activation::relu6),
                  shape(2, 5, 4, 8, 3, 1, 1, 0, 1, Activation::none)};
  nn::Rng rng(13);
  std::vector<float> xv;
  std::vector<std::vector<float>> wv(3), bv(3);
  for (int attempt = 0;; ++attempt) {
    ASSERT_LT(attempt, 50) << "no draw keeps the activation inputs off the kinks";
    xv = random_floats(rng, 2 * 9 * 7 * 4, -1, 1);
    for (size_t i = 0; i < 3; ++i) {
      const auto& s = chain.layers[i];
      wv[i] = random_floats(rng, size_t(s.cout * s.k * s.k * (s.cin / s.groups)), -1, 1);
      bv[i] = random_floats(rng, size_t(s.cout), -1, 1);
    }
    std::vector<std::vector<double>> pre, wd, bd;
    for (size_t i = 0; i < 3; ++i) wd.push_back(widen(wv[i])), bd.push_back(widen(bv[i]));
    chain.run(wd, bd, widen(xv), &pre);
    if (!near_kink(pre[0], Activation::relu) && !near_kink(pre[1], Activation::relu6)) break;
  }
  const auto& last = chain.layers.back();
  const auto tv = random_floats(rng, size_t(last.n * last.ho() * last.wo() * last.cout), -1, 1);

  std::vector<std::vector<double>> wd, bd;
  for (size_t i = 0; i < 3; ++i) wd.push_back(widen(wv[i])), bd.push_back(widen(bv[i]));
  const auto xd = widen(xv), td = widen(tv);
  const std::vector<double> one{1.0};  // finite_differences of L = 1 * mse
  auto mse_of = [&](const auto& w, const auto& b, const auto& x) {
    return std::vector<double>{ref::mse(chain.run(w, b, x), td)};
  };
  std::vector<std::vector<double>> want;  // x, then w0, b0, w1, b1, w2, b2
  want.push_back(finite_differences(xd, one, [&](const auto& v) { return mse_of(wd, bd, v); }));
  for (size_t i = 0; i < 3; ++i) {
    want.push_back(finite_differences(wd[i], one, [&](const auto& v) {
      auto w = wd;
      w[i] = v;
      return mse_of(w, bd, xd);
    }));
    want.push_back(finite_differences(bd[i], one, [&](const auto& v) {
      auto b = bd;
      b[i] = v;
      return mse_of(wd, b, xd);
    }));
  }

  nn::Tape tape(ctx());
  const Tensor x = Tensor::from(ctx(), {2, 9, 7, 4}, xv, "x");
  const Tensor target = Tensor::from(ctx(), {last.n, last.ho(), last.wo(), last.cout}, tv, "target");
  std::vector<nn::Parameter> w(3), b(3);
  tape.track(x);
  for (size_t i = 0; i < 3; ++i) {
    const auto& s = chain.layers[i];
    w[i].name = "conv" + std::to_string(i) + ".weight";
    w[i].value = Tensor::from(ctx(), {s.cout, s.k, s.k, s.cin / s.groups}, wv[i], w[i].name);
    b[i].name = "conv" + std::to_string(i) + ".bias";
    b[i].value = Tensor::from(ctx(), {s.cout}, bv[i], b[i].name);
    tape.track(w[i].value);
    tape.track(b[i].value);
  }
  vk::Recorder rec(ctx());
  Tensor v = x;
  for (size_t i = 0; i < 3; ++i) {
    const auto& s = chain.layers[i];
    ops::Conv2dParams p;
    p.kernel = s.k, p.stride = s.stride, p.padding = s.pad, p.groups = s.groups, p.activation = s.act;
    v = nn::conv2d(rec, &tape, v, w[i], &b[i], p);
  }
  const Tensor loss = nn::mse_loss(rec, &tape, v, target);
  tape.backward(rec, loss);
  rec.submit_and_wait();
  std::vector<const Tensor*> leaves{&x};
  for (size_t i = 0; i < 3; ++i) leaves.push_back(&w[i].value), leaves.push_back(&b[i].value);
  for (size_t i = 0; i < leaves.size(); ++i) {
    SCOPED_TRACE(leaves[i]->name());
    const Tensor* g = tape.find_grad(*leaves[i]);
    ASSERT_NE(g, nullptr);
    EXPECT_TRUE(ref::all_close(g->download<float>(), want[i], 2e-5 * max_abs(want[i]), 1e-4));
  }
}

TEST_F(Conv2d, RejectsBadShapes) {
  const Tensor x = Tensor::empty(ctx(), {1, 5, 5, 6}, DType::f32, "x");
  const Tensor w = Tensor::empty(ctx(), {4, 3, 3, 6}, DType::f32, "w");
  const Tensor y_bad = Tensor::empty(ctx(), {1, 5, 5, 3}, DType::f32, "y");
  vk::Recorder rec(ctx());
  ops::Conv2dParams p;
  EXPECT_THROW(ops::conv2d_forward(rec, x, w, Tensor(), p, y_bad), Error);
  p.groups = 4;  // 6 input channels are not divisible by 4 groups
  EXPECT_THROW(ops::conv2d_forward(rec, x, w, Tensor(), p, Tensor::empty(ctx(), {1, 5, 5, 4})), Error);
  p.groups = 1;
  p.kernel = 7;  // does not fit 5 + 2 padding
  p.padding = 0;
  EXPECT_THROW(ops::conv2d_output_size(5, p), Error);
  p.kernel = 3;
  p.padding = 1;
  const Tensor y = Tensor::empty(ctx(), {1, 5, 5, 4}, DType::f32, "y");
  EXPECT_THROW(ops::conv2d_forward(rec, x, w, Tensor::empty(ctx(), {3}, DType::f32, "b"), p, y), Error);
  const Tensor dx_bad = Tensor::empty(ctx(), {1, 5, 4, 6}, DType::f32, "dx");
  EXPECT_THROW(ops::conv2d_backward(rec, x, w, p, y, y, {{dx_bad, false}, {}, {}}), Error);
  EXPECT_THROW(ops::conv2d_backward(rec, x, w, p, y, Tensor::empty(ctx(), {1, 5, 5, 3}), {}), Error);
  p.scheme = "depthwise";  // 6 -> 4 channels with one group is not depthwise
  EXPECT_THROW(ops::conv2d_scheme(ctx(), p, 6, 4), Error);
}

}  // namespace
}  // namespace uniplane
