#include "tools/bench/conv2d_bench.h"

#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "engine/ops/conv2d.h"
#include "engine/ops/gemm.h"
#include "engine/tensor.h"
#include "engine/vk/context.h"
#include "engine/vk/profiler.h"
#include "tools/bench/bench_util.h"

namespace uniplane::bench {

namespace {

struct Layer {
  const char* label;
  int64_t n, h, w, cin, cout, k, stride, groups;
};

std::vector<float> random_values(int64_t count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> v(static_cast<size_t>(count));
  for (float& x : v) x = u(rng);
  return v;
}

struct Timing {
  double wall_ms, device_ms;
  std::map<std::string, double> op_ms;  // device time per op name, mean over the repeats
};

// Median wall time (record + submit + fence) and median device time (sum of the submission's
// dispatch timestamps) of `record`, after one warm-up run.
Timing time_it(vk::Context& ctx, int repeats, const std::function<void(vk::Recorder&)>& record) {
  auto once = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    vk::Recorder rec(ctx);
    record(rec);
    rec.submit_and_wait();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() * 1e3;
  };
  once();
  ctx.profiler()->clear();
  std::vector<double> wall;
  for (int r = 0; r < repeats; ++r) wall.push_back(once());
  std::map<uint64_t, double> per_submission;
  std::map<std::string, double> op_ms;
  for (const vk::ProfiledDispatch& e : ctx.profiler()->events()) {
    per_submission[e.submission] += e.ms();
    op_ms[e.name] += e.ms() / repeats;
  }
  std::vector<double> device;
  for (const auto& [sub, ms] : per_submission) device.push_back(ms);
  return {median(wall), median(device), op_ms};
}

void print_row(std::ostream& out, const std::string& what, double flops, const Timing& t) {
  out << "  " << what << std::string(what.size() < 34 ? 34 - what.size() : 1, ' ')
      << fmt("%8.3f", t.device_ms) << " ms " << fmt("%7.1f", flops / (t.device_ms * 1e-3) * 1e-9)
      << " GFLOP/s   (wall " << fmt("%.3f", t.wall_ms) << " ms)\n";
  if (t.op_ms.size() < 2) return;
  out << "      split:";
  for (const auto& [name, ms] : t.op_ms) out << " " << name << " " << fmt("%.2f", ms);
  out << " ms\n";
}

void bench_gemm(vk::Context& ctx, int repeats, int64_t m, int64_t n, int64_t k, bool trans_b,
                std::ostream& out) {
  const Tensor a = Tensor::from(ctx, {m, k}, random_values(m * k, 1), "A");
  const Tensor b = Tensor::from(ctx, trans_b ? Shape{n, k} : Shape{k, n}, random_values(n * k, 2), "B");
  const Tensor c = Tensor::empty(ctx, {m, n}, DType::f32, "C");
  ops::GemmOptions g;
  g.trans_b = trans_b;
  const Timing t = time_it(ctx, repeats, [&](vk::Recorder& rec) { ops::gemm(rec, a, b, c, g); });
  print_row(out,
            "gemm " + std::to_string(m) + "x" + std::to_string(n) + "x" + std::to_string(k) + " (" +
                ops::gemm_describe(ctx, m, n, k) + ")",
            2.0 * double(m) * double(n) * double(k), t);
}

}  // namespace

void run_conv2d_bench(vk::Context& ctx, const Conv2dBenchOptions& o, std::ostream& out) {
  if (o.repeats < 1) throw Error("bench conv2d: --repeats must be >= 1");
  if (!ctx.profiler()) throw Error("bench conv2d: the context needs profiling on for kernel timestamps");
  const std::vector<Layer> layers = {
      {"3x3 dense", 1, 120, 160, 32, 32, 3, 1, 1},
      {"1x1 pointwise", 1, 60, 80, 40, 80, 1, 1, 1},
      {"3x3 depthwise", 1, 120, 160, 32, 32, 3, 1, 32},
      {"3x3 depthwise stride 2", 1, 120, 160, 48, 48, 3, 2, 48},
      {"5x5 depthwise", 1, 60, 80, 120, 120, 5, 1, 120},
  };
  out << "conv2d on " << ctx.caps().name
      << ", NHWC f32, bias + ReLU fused, device time (timestamps) median of " << o.repeats
      << " repeats; backward = dx + dW + db\n";
  out << "reference GEMMs (same run):\n";
  bench_gemm(ctx, o.repeats, 1024, 1024, 1024, false, out);
  for (const Layer& l : layers) {
    ops::Conv2dParams p;
    p.kernel = l.k;
    p.stride = l.stride;
    p.padding = l.k / 2;
    p.groups = l.groups;
    p.activation = ops::Activation::relu;
    const int64_t ho = ops::conv2d_output_size(l.h, p), wo = ops::conv2d_output_size(l.w, p);
    const int64_t kdim = l.k * l.k * (l.cin / l.groups), pixels = l.n * ho * wo;
    const double flops = 2.0 * double(pixels) * double(l.cout) * double(kdim);
    out << l.label << ": " << l.n << "x" << l.h << "x" << l.w << "x" << l.cin << " -> " << l.cout << ", k"
        << l.k << " s" << l.stride << " groups " << l.groups << ", " << fmt("%.1f", flops * 1e-6)
        << " MFLOP forward (2 x pixels x Cout x k k Cin/groups), backward 2x that; automatic scheme '"
        << ops::conv2d_scheme(ctx, p, l.cin, l.cout) << "'\n";
    if (l.groups == 1) bench_gemm(ctx, o.repeats, pixels, l.cout, kdim, true, out);
    const Tensor x =
        Tensor::from(ctx, {l.n, l.h, l.w, l.cin}, random_values(l.n * l.h * l.w * l.cin, 3), "x");
    const Tensor w =
        Tensor::from(ctx, {l.cout, l.k, l.k, l.cin / l.groups}, random_values(l.cout * kdim, 4), "w");
    const Tensor b = Tensor::from(ctx, {l.cout}, random_values(l.cout, 5), "b");
    const Tensor y = Tensor::empty(ctx, {l.n, ho, wo, l.cout}, DType::f32, "y");
    const Tensor dy = Tensor::from(ctx, y.shape(), random_values(y.numel(), 6), "dy");
    const Tensor dx = Tensor::empty(ctx, x.shape(), DType::f32, "dx");
    const Tensor dw = Tensor::empty(ctx, w.shape(), DType::f32, "dw");
    const Tensor db = Tensor::empty(ctx, b.shape(), DType::f32, "db");
    std::vector<std::string> schemes = {ops::conv2d_scheme(ctx, p, l.cin, l.cout)};
    if (!o.auto_only)
      for (const char* s : {"gemm", "implicit-gemm", "im2col+gemm", "depthwise", "direct"}) {
        ops::Conv2dParams q = p;
        q.scheme = s;
        try {
          ops::conv2d_scheme(ctx, q, l.cin, l.cout);
        } catch (const Error&) {
          continue;
        }
        if (s != schemes[0]) schemes.push_back(s);
      }
    for (const std::string& s : schemes) {
      ops::Conv2dParams q = p;
      q.scheme = s;
      const Timing fwd =
          time_it(ctx, o.repeats, [&](vk::Recorder& rec) { ops::conv2d_forward(rec, x, w, b, q, y); });
      print_row(out, "forward  " + s, flops, fwd);
      const Timing bwd = time_it(ctx, o.repeats, [&](vk::Recorder& rec) {
        ops::conv2d_backward(rec, x, w, q, y, dy, {{dx, false}, {dw, false}, {db, false}});
      });
      print_row(out, "backward " + s, 2.0 * flops, bwd);
    }
  }
}

}  // namespace uniplane::bench
