// ops::conv2d_forward / conv2d_backward and the tape wrapper nn::conv2d in the op harness: every scheme
// (gemm, im2col+gemm, implicit-gemm where the GEMM packs, depthwise, direct; forced where the automatic
// choice is another) on odd sizes, batch 2, stride 1 and 2, with and without bias, every activation, the
// im2col scheme also split into several row chunks; the forward against the double reference
// (tests/reference/conv2d.h), the backward (dx, dW, db through the activation) against central
// differences of it; and a dense 3x3 stride 2 -> depthwise 3x3 -> 1x1 chain through the tape. A case
// fails if the scheme that runs is not the one it names. Inputs are redrawn until no ReLU / ReLU6 input
// lies within 1e-4 of a kink (a step of h = 1e-6 moves a pre-activation by <= ~1e-5); ReLU6 inputs spread
// past 6 so both kinks are crossed.
//
// Tolerances: forward 3e-5 + 1e-5 |y| (f32 sums of <= 75 products of values <= 1 in magnitude);
// gradients 2e-5 max|g| + 1e-4 |g|. The schemes' dispatches (chunks, packing) follow the device: the costs
// are not declared here. Bench rows: the backbone's layer types (3x3 dense, 1x1 pointwise, 3x3 depthwise
// at stride 1 and 2, 5x5 depthwise; bias + ReLU) with every scheme that applies, forward and backward
// (dx + dW + db), each dense convolution beside the GEMM of its shape and a 1024^3 GEMM.
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/nn/functional_conv2d.h"
#include "engine/nn/rng.h"
#include "engine/ops/conv2d.h"
#include "engine/ops/gemm.h"
#include "engine/util/error.h"
#include "tests/ops/families.h"
#include "tests/reference/conv2d.h"

namespace uniplane::test {

namespace {

using ops::Activation;

ref::Conv2dShape shape(int64_t n, int64_t h, int64_t w, int64_t cin, int64_t cout, int64_t k, int64_t stride,
                       int64_t pad, int64_t groups, Activation act) {
  ref::Conv2dShape s;
  s.n = n, s.h = h, s.w = w, s.cin = cin, s.cout = cout, s.k = k, s.stride = stride, s.pad = pad;
  s.groups = groups, s.act = act;
  return s;
}

struct Conv {
  ref::Conv2dShape s;
  bool bias = true;
  uint64_t max_patch_bytes = 0;
  std::string scheme;  // "dense": the automatic choice for groups 1 (implicit-gemm or im2col+gemm)
  bool force = false;  // run `scheme` instead of the automatic choice
};

ops::Conv2dParams params_of(const Conv& c) {
  ops::Conv2dParams p;
  p.kernel = c.s.k, p.stride = c.s.stride, p.padding = c.s.pad, p.groups = c.s.groups;
  p.activation = c.s.act;
  p.max_patch_bytes = c.max_patch_bytes;
  if (c.force) p.scheme = c.scheme;
  return p;
}

Shape weight_shape(const ref::Conv2dShape& s) {
  return {s.cout, s.k, s.k, s.cin / s.groups};
}

bool near_kink(const std::vector<double>& z, Activation act) {
  if (act != Activation::relu && act != Activation::relu6) return false;
  for (double v : z)
    if (std::abs(v) < 1e-4 || (act == Activation::relu6 && std::abs(v - 6.0) < 1e-4)) return true;
  return false;
}

// Redraws inputs (x first, in its range; then weights and biases in [-1, 1]) until `on_kink` is false.
std::function<void(std::vector<std::vector<float>>&)> off_kinks(
    uint64_t seed, double x_range, std::function<bool(const std::vector<std::vector<double>>&)> on_kink) {
  return [=](std::vector<std::vector<float>>& x) {
    nn::Rng rng(seed, "conv2d.kinks");
    for (int attempt = 0;; ++attempt) {
      std::vector<std::vector<double>> d;
      for (const auto& v : x) d.emplace_back(v.begin(), v.end());
      if (!on_kink(d)) return;
      if (attempt == 50) throw std::logic_error("no draw keeps the activation inputs off the kinks");
      for (size_t i = 0; i < x.size(); ++i)
        for (float& v : x[i]) v = float(i == 0 ? rng.uniform(-x_range, x_range) : rng.uniform(-1, 1));
    }
  };
}

OpCase conv_case(const Conv& c, bool gradients, uint64_t seed) {
  const ref::Conv2dShape s = c.s;
  const ops::Conv2dParams p = params_of(c);
  OpCase o;
  char name[128];
  std::snprintf(name, sizeof name, "%lldx%lldx%lldx%lld_to%lld_k%lld_s%lld_p%lld_g%lld_%s%s%s_%s%s",
                (long long)s.n, (long long)s.h, (long long)s.w, (long long)s.cin, (long long)s.cout,
                (long long)s.k, (long long)s.stride, (long long)s.pad, (long long)s.groups,
                ops::activation_name(s.act), c.bias ? "_bias" : "", c.max_patch_bytes ? "_chunked" : "",
                c.scheme.c_str(), c.force ? "_forced" : "");
  o.name = name;
  const double xr = gradients && s.act == Activation::relu6 ? 3.0 : 1.0;
  o.inputs = {{"x", {s.n, s.h, s.w, s.cin}, -xr, xr}, {"w", weight_shape(s)}};
  if (c.bias) o.inputs.push_back({"b", {s.cout}});
  o.seed = seed;
  if (gradients)
    o.prepare = off_kinks(seed, xr, [s](const std::vector<std::vector<double>>& x) {
      return near_kink(ref::conv2d_linear(s, x[0], x[1], x.size() > 2 ? x[2] : std::vector<double>{}), s.act);
    });
  o.forward = [c, s, p](vk::Recorder& rec, nn::Tape*, const std::vector<Tensor>& x) {
    vk::Context& ctx = x[0].context();
    const std::string want = c.scheme != "dense"                                  ? c.scheme
                             : ops::gemm_accepts_packed_a(ctx, s.k * s.k * s.cin) ? "implicit-gemm"
                                                                                  : "im2col+gemm";
    const std::string got = ops::conv2d_scheme(ctx, p, s.cin, s.cout);
    if (got != want)
      throw std::logic_error("conv2d runs scheme '" + got + "', the case names '" + want + "'");
    const Tensor y = Tensor::empty(ctx, {s.n, s.ho(), s.wo(), s.cout}, DType::f32, "y");
    ops::conv2d_forward(rec, x[0], x[1], x.size() > 2 ? x[2] : Tensor(), p, y);
    return std::vector<Tensor>{y};
  };
  o.reference = [s](const HostInputs& x) {
    return std::vector<std::vector<double>>{
        ref::conv2d(s, x[0], x[1], x.size() > 2 ? x[2] : std::vector<double>{})};
  };
  o.forward_tol = {3e-5, 1e-5};
  o.check_cost = false;
  if (!gradients) return o;
  o.backward_via = OpCase::Backward::explicit_op;
  o.backward = [p](vk::Recorder& rec, const std::vector<Tensor>& x, const std::vector<Tensor>& y,
                   const Tensor& dy) {
    std::vector<Tensor> g;
    for (const Tensor& t : x) g.push_back(Tensor::empty(t.context(), t.shape(), DType::f32, "d" + t.name()));
    ops::conv2d_backward(rec, x[0], x[1], p, y[0], dy,
                         {{g[0], false}, {g[1], false}, {g.size() > 2 ? g[2] : Tensor(), false}});
    return g;
  };
  o.grad_tol = {0, 1e-4, 2e-5};
  return o;
}

// x -> dense 3x3 stride 2 (ReLU) -> depthwise 3x3 (ReLU6) -> 1x1 (none), every weight and bias and x
// differentiated, through nn::conv2d on the tape.
OpCase chain_case() {
  const std::vector<ref::Conv2dShape> layers = {shape(2, 9, 7, 4, 8, 3, 2, 1, 1, Activation::relu),
                                                shape(2, 5, 4, 8, 8, 3, 1, 1, 8, Activation::relu6),
                                                shape(2, 5, 4, 8, 3, 1, 1, 0, 1, Activation::none)};
  OpCase o;
  o.name = "tape_chain_dense_depthwise_pointwise";
  o.inputs = {{"x", {2, 9, 7, 4}}};
  for (size_t i = 0; i < layers.size(); ++i) {
    o.inputs.push_back({"conv" + std::to_string(i) + ".weight", weight_shape(layers[i])});
    o.inputs.push_back({"conv" + std::to_string(i) + ".bias", {layers[i].cout}});
  }
  o.seed = 13;
  // Every layer's output; `on_kink` set when a ReLU / ReLU6 input lies near its kink.
  const auto run = [layers](const std::vector<std::vector<double>>& x, bool* on_kink) {
    std::vector<double> v = x[0];
    for (size_t i = 0; i < layers.size(); ++i) {
      if (on_kink && near_kink(ref::conv2d_linear(layers[i], v, x[1 + 2 * i], x[2 + 2 * i]), layers[i].act))
        *on_kink = true;
      v = ref::conv2d(layers[i], v, x[1 + 2 * i], x[2 + 2 * i]);
    }
    return v;
  };
  o.prepare = off_kinks(13, 1.0, [run](const std::vector<std::vector<double>>& x) {
    bool kink = false;
    run(x, &kink);
    return kink;
  });
  o.forward = [layers](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& x) {
    Tensor v = x[0];
    for (size_t i = 0; i < layers.size(); ++i) {
      const auto& s = layers[i];
      nn::Parameter w, b;
      w.name = x[1 + 2 * i].name(), w.shape = x[1 + 2 * i].shape(), w.value = x[1 + 2 * i];
      b.name = x[2 + 2 * i].name(), b.shape = x[2 + 2 * i].shape(), b.value = x[2 + 2 * i];
      ops::Conv2dParams p;
      p.kernel = s.k, p.stride = s.stride, p.padding = s.pad, p.groups = s.groups, p.activation = s.act;
      v = nn::conv2d(rec, tape, v, w, &b, p);
    }
    return std::vector<Tensor>{v};
  };
  o.reference = [run](const HostInputs& x) { return std::vector<std::vector<double>>{run(x, nullptr)}; };
  o.forward_tol = {3e-5, 1e-5};
  o.check_cost = false;
  o.backward_via = OpCase::Backward::tape;
  o.grad_tol = {0, 1e-4, 2e-5};
  return o;
}

std::vector<OpCase> test_cases() {
  const std::vector<Conv> forward = {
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
  std::vector<OpCase> out;
  uint64_t seed = 11;
  for (const Conv& c : forward) out.push_back(conv_case(c, false, seed++));
  const std::vector<Conv> backward = {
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
  for (const Conv& c : backward) out.push_back(conv_case(c, true, seed++));
  out.push_back(chain_case());
  return out;
}

// The backbone's layer types, bias + ReLU, every scheme that applies (the automatic one first), forward
// and backward; beside each dense one the GEMM of its shape (pixels x Cout x k k Cin), and a 1024^3 GEMM.
OpCase gemm_case(int64_t m, int64_t n, int64_t k, bool trans_b) {
  OpCase o;
  o.name = "gemm_" + std::to_string(m) + "x" + std::to_string(n) + "x" + std::to_string(k);
  o.inputs = {{"a", {m, k}}, {"b", trans_b ? Shape{n, k} : Shape{k, n}}};
  o.forward = [m, n, trans_b](vk::Recorder& rec, nn::Tape*, const std::vector<Tensor>& x) {
    const Tensor c = Tensor::empty(x[0].context(), {m, n}, DType::f32, "c");
    ops::GemmOptions g;
    g.trans_b = trans_b;
    ops::gemm(rec, x[0], x[1], c, g);
    return std::vector<Tensor>{c};
  };
  return o;
}

std::vector<OpCase> bench_cases() {
  struct Layer {
    const char* label;
    int64_t h, w, cin, cout, k, stride, groups;
  };
  std::vector<OpCase> out{gemm_case(1024, 1024, 1024, false)};
  for (const Layer& l : std::vector<Layer>{{"3x3_dense_120x160x32", 120, 160, 32, 32, 3, 1, 1},
                                           {"1x1_pointwise_60x80x40_to80", 60, 80, 40, 80, 1, 1, 1},
                                           {"3x3_depthwise_120x160x32", 120, 160, 32, 32, 3, 1, 32},
                                           {"3x3_depthwise_s2_120x160x48", 120, 160, 48, 48, 3, 2, 48},
                                           {"5x5_depthwise_60x80x120", 60, 80, 120, 120, 5, 1, 120}}) {
    const ref::Conv2dShape s =
        shape(1, l.h, l.w, l.cin, l.cout, l.k, l.stride, l.k / 2, l.groups, Activation::relu);
    if (l.groups == 1) out.push_back(gemm_case(s.ho() * s.wo(), l.cout, l.k * l.k * l.cin, true));
    for (const char* scheme : {"", "gemm", "implicit-gemm", "im2col+gemm", "depthwise", "direct"}) {
      Conv c{s, true, 0, scheme, true};
      OpCase o = conv_case(c, true, 3);
      o.prepare = nullptr;
      o.supported = [c, s](vk::Context& ctx) {
        try {
          const ops::Conv2dParams p = params_of(c);
          const std::string automatic =
              ops::conv2d_scheme(ctx, params_of({s, true, 0, "", true}), s.cin, s.cout);
          // Each scheme once: the automatic one under "", the others by name.
          return c.scheme.empty() || ops::conv2d_scheme(ctx, p, s.cin, s.cout) != automatic;
        } catch (const Error&) {
          return false;  // the scheme does not apply
        }
      };
      o.forward = [p = params_of(c), s](vk::Recorder& rec, nn::Tape*, const std::vector<Tensor>& x) {
        const Tensor y = Tensor::empty(x[0].context(), {s.n, s.ho(), s.wo(), s.cout}, DType::f32, "y");
        ops::conv2d_forward(rec, x[0], x[1], x[2], p, y);
        return std::vector<Tensor>{y};
      };
      o.name = std::string(l.label) + "_" + (c.scheme.empty() ? "auto" : c.scheme);
      out.push_back(o);
    }
  }
  return out;
}

}  // namespace

OpFamily conv2d_family() {
  return {"conv2d", test_cases, bench_cases};
}

}  // namespace uniplane::test
