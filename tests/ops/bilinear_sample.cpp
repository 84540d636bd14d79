// ops::bilinear_sample and its tape wrapper nn::bilinear_sample in the op harness: the forward's samples
// and valid flags for every shape of tests/support/bilinear_cases.h (odd sizes, both paddings; points
// inside, on the borders, outside, exactly on pixel centres and NaN), and the gradients of the image and
// of the points through the tape against central differences (h = 1e-6) of the double forward, with
// points at least 0.1 from integer coordinates (the kernel's kinks), inside, partly outside and (border)
// clamped.
//
// Tolerances: the forward sums 4 products of weights and values below 1 in float: atol 1e-6; valid is
// exact. Gradients: 1e-5 max|g| + 1e-6 absolute, 1e-4 relative. The backward's dispatches bin the points
// into cells whose count follows the data: the costs are not declared here.
#include <cmath>
#include <string>
#include <vector>

#include "engine/nn/functional_bilinear_sample.h"
#include "engine/ops/bilinear_sample.h"
#include "tests/ops/families.h"
#include "tests/reference/bilinear_sample.h"
#include "tests/support/bilinear_cases.h"
#include "tools/bench/bench_util.h"
#include "tools/bench/bilinear_peer.h"

namespace uniplane::test {

namespace {

OpCase bilinear_case(const ref::BilinearShape& s, bool gradients, uint64_t seed) {
  OpCase c;
  c.name = shape_string({s.n, s.h, s.w, s.c}) + "_P" + std::to_string(s.p);
  c.name += s.border ? "_border" : "_zeros";
  c.name += gradients ? "_tape" : "";
  c.inputs = {{"image", {s.n, s.h, s.w, s.c}}, {"points", {s.n, s.p, 2}}};
  c.seed = seed;
  c.prepare = [s, seed, gradients](std::vector<std::vector<float>>& x) {
    nn::Rng rng(seed, "bilinear.points");
    if (!gradients) {
      x[1] = mixed_points(rng, s.n, s.p, s.h, s.w);
      return;
    }
    for (size_t i = 0; i < x[1].size(); ++i) {  // off the kinks at integer coordinates
      const double hi = double(i % 2 ? s.h : s.w);
      x[1][i] = float(std::floor(rng.uniform(-1.5, hi + 0.5)) + rng.uniform(0.1, 0.9));
    }
  };
  const ops::BilinearSampleOptions o{s.border ? ops::SamplePadding::border : ops::SamplePadding::zeros};
  c.forward = [s, o](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& x) {
    if (tape) return std::vector<Tensor>{nn::bilinear_sample(rec, tape, x[0], x[1], o)};
    const Tensor out = Tensor::empty(x[0].context(), {s.n, s.p, s.c}, DType::f32, "out");
    const Tensor valid = Tensor::empty(x[0].context(), {s.n, s.p}, DType::f32, "valid");
    ops::bilinear_sample(rec, x[0], x[1], out, valid, o);
    return std::vector<Tensor>{out, valid};
  };
  c.reference = [s](const HostInputs& x) {
    return std::vector<std::vector<double>>{ref::bilinear_sample(s, x[0], x[1]),
                                            ref::bilinear_valid(s, x[1])};
  };
  c.forward_tol = {1e-6, 0};
  c.output_tol = {{0, 0}};
  c.check_cost = false;
  if (!gradients) return c;
  c.backward_via = OpCase::Backward::tape;
  c.grad_tol = {1e-6, 1e-4, 1e-5};
  return c;
}

std::vector<OpCase> test_cases() {
  std::vector<OpCase> out;
  uint64_t seed = 5;
  for (const ref::BilinearShape& s : bilinear_shapes()) out.push_back(bilinear_case(s, false, seed++));
  for (const bool border : {false, true})
    out.push_back(bilinear_case({2, 4, 5, 3, 13, border}, true, seed++));
  return out;
}

// A fragment's feature maps (9 views of 120x160x24, PlanarRecon's 1/4 level of 640x480) sampled at 200k
// points in all, uniform over the maps' frustum (half a map pixel beyond the texel centres), zeros
// padding: the forward and the backward to the maps and the points, beside the OpenMP CPU peer
// (tools/bench/bilinear_peer.h) on 2 threads and on 1.
OpCase bench_case() {
  const ref::BilinearShape s{9, 120, 160, 24, (200000 + 8) / 9, false};
  OpCase c = bilinear_case(s, false, 5);
  c.name = "9x120x160x24_200k_points";
  c.prepare = [s](std::vector<std::vector<float>>& x) {
    nn::Rng rng(5, "bilinear.bench_points");
    for (size_t i = 0; i < x[1].size(); ++i)
      x[1][i] = float(rng.uniform(-0.5, double(i % 2 ? s.h : s.w) - 0.5));
  };
  c.backward_via = OpCase::Backward::explicit_op;
  c.backward = [](vk::Recorder& rec, const std::vector<Tensor>& x, const std::vector<Tensor>&,
                  const Tensor& dy) {
    vk::Context& ctx = x[0].context();
    const Tensor di = Tensor::empty(ctx, x[0].shape(), DType::f32, "dimage");
    const Tensor dp = Tensor::empty(ctx, x[1].shape(), DType::f32, "dpoints");
    ops::bilinear_sample_backward(rec, x[0], x[1], dy, {{di, false}, {dp, false}});
    return std::vector<Tensor>{di, dp};
  };
  c.cpu_peer = [s](const std::vector<std::vector<float>>& x, int repeats) {
    nn::Rng rng(6, "bilinear.bench_grad");
    std::vector<float> grad(size_t(s.n * s.p * s.c));
    for (float& g : grad) g = float(rng.uniform(-1, 1));
    const bench::PeerBilinearProblem problem{s.n, s.h, s.w, s.c, s.p, &x[0], &x[1], &grad};
    std::vector<OpCase::PeerTiming> out;
    for (const int threads : {2, 1}) {
      const bench::PeerBilinearResult r = bench::cpu_bilinear(problem, repeats, threads);
      out.push_back({"OpenMP " + std::to_string(threads) + " thr", bench::median(r.forward_seconds) * 1e3,
                     bench::median(r.backward_seconds) * 1e3});
    }
    return out;
  };
  return c;
}

std::vector<OpCase> bench_cases() {
  return {bilinear_case({1, 60, 80, 64, 65536, false}, false, 1), bench_case()};
}

}  // namespace

OpFamily bilinear_sample_family() {
  return {"bilinear_sample", test_cases, bench_cases};
}

}  // namespace uniplane::test
