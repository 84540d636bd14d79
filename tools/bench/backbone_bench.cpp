#include "tools/bench/backbone_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "engine/nn/functional_losses.h"
#include "engine/nn/tape.h"
#include "engine/ops/conv2d.h"
#include "engine/ops/elementwise.h"
#include "engine/ops/gemm.h"
#include "engine/tensor.h"
#include "engine/util/error.h"
#include "engine/vk/context.h"
#include "engine/vk/profiler.h"
#include "engine/vk/recorder.h"
#include "host/backbone/mnasnet_fpn.h"
#include "tools/bench/bench_util.h"
#include "tools/bench/python_peer.h"

namespace uniplane::bench {

namespace {

using backbone::ConvKind;

std::vector<float> random_values(int64_t count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> v(static_cast<size_t>(count));
  for (float& x : v) x = u(rng);
  return v;
}

struct Timing {
  double wall_ms, device_ms;
};

// Median wall (record + submit + fence) and device time (sum of the submission's timestamps), one warm-up.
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
  for (const vk::ProfiledDispatch& e : ctx.profiler()->events()) per_submission[e.submission] += e.ms();
  std::vector<double> device;
  for (const auto& [sub, ms] : per_submission) device.push_back(ms);
  ctx.profiler()->clear();
  return {median(wall), median(device)};
}

backbone::MnasFpnConfig load_config(const std::string& name) {
  if (name == "small" || name == "paper") return backbone::MnasFpnConfig::preset(name);
  std::ifstream in(name);
  if (!in) throw Error("bench backbone: cannot open config '" + name + "' (or use small / paper)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error("bench backbone: " + name + ": " + e.what());
  }
  return backbone::MnasFpnConfig::from_json(j, name);
}

void print_line(std::ostream& out, const std::string& what, double flops, const Timing& t, int64_t batch) {
  out << "  " << what << std::string(what.size() < 30 ? 30 - what.size() : 1, ' ')
      << fmt("%9.2f", t.device_ms) << " ms  " << fmt("%8.2f", t.device_ms / double(batch)) << " ms/image  "
      << fmt("%6.2f", flops / (t.device_ms * 1e-3) * 1e-9) << " GFLOP/s  (wall " << fmt("%.1f", t.wall_ms)
      << " ms)\n";
}

int lavapipe_threads() {
  if (const char* v = std::getenv("LP_NUM_THREADS"); v && std::atoi(v) > 0) return std::atoi(v);
  return int(std::max(1u, std::thread::hardware_concurrency()));
}

// PyTorch's CPU build of the same network, same size, batch and threads; ratios are peer time / ours
// (above 1: ours is faster), ours taken as wall time, the figure a user waits for.
void print_torch_peer(std::ostream& out, const BackboneBenchOptions& o, const backbone::MnasFpnConfig& config,
                      int64_t parameters, const Timing& ours_eval, const Timing& ours_train) {
  const int threads = o.peer_threads > 0 ? o.peer_threads : lavapipe_threads();
  const std::string script =
      o.torch_peer_script.empty() ? python_peer_script("backbone_torch_peer.py") : o.torch_peer_script;
  const PythonPeerResult r = run_python_peer(
      script, {"--height", std::to_string(config.height), "--width", std::to_string(config.width), "--alpha",
               fmt("%g", config.alpha), "--batch", std::to_string(o.batch), "--threads",
               std::to_string(threads), "--repeats", std::to_string(o.repeats)});
  if (!r.figures) {
    out << "  peer PyTorch: skipped (" << r.skipped_because << ")\n";
    return;
  }
  const nlohmann::json& j = *r.figures;
  const double n = double(o.batch), eval_ms = j.at("eval_ms").get<double>(),
               train_ms = j.at("train_ms").get<double>();
  out << "  peer PyTorch " << j.at("torch").get<std::string>() << " (CPU, " << j.at("threads").get<int>()
      << " threads, channels-last, BN folded for eval; wall, median of " << o.repeats << "; "
      << j.at("parameters").get<int64_t>() << " parameters, ours " << parameters << "):\n"
      << "    forward (eval)            " << fmt("%8.2f", eval_ms / n) << " ms/image   ours "
      << fmt("%8.2f", ours_eval.wall_ms / n) << " ms/image wall   ours/peer speed "
      << fmt("%.2f", eval_ms / ours_eval.wall_ms) << "x\n"
      << "    forward + backward        " << fmt("%8.2f", train_ms / n) << " ms/image   ours "
      << fmt("%8.2f", ours_train.wall_ms / n) << " ms/image wall   ours/peer speed "
      << fmt("%.2f", train_ms / ours_train.wall_ms) << "x\n";
}

}  // namespace

void run_backbone_bench(vk::Context& ctx, const BackboneBenchOptions& o, std::ostream& out) {
  if (!ctx.profiler()) throw Error("bench backbone: the context needs profiling on for kernel timestamps");
  if (o.batch < 1 || o.repeats < 1) throw Error("bench backbone: --batch and --repeats must be >= 1");
  const backbone::MnasFpnConfig config = load_config(o.config);
  backbone::MnasFpn net(config);
  net.materialize(ctx, 1);
  const int64_t n = o.batch;
  const auto layers = net.conv_layers();
  const double fwd_flops = net.forward_flops_per_image() * double(n);
  out << "bench backbone: " << config.to_json().dump() << ", batch " << n << ", " << net.arena().numel()
      << " parameters, " << layers.size() << " convolutions, " << fmt("%.3f", fwd_flops / double(n) * 1e-9)
      << " GFLOP per image forward (backward counted as 2x), device time (timestamps, dispatches serialised) "
      << "median of " << o.repeats << " on " << ctx.caps().name << "\n";

  const Tensor x = Tensor::from(ctx, {n, config.height, config.width, 3},
                                random_values(n * config.height * config.width * 3, 3), "image");
  // Inference: eval mode, batch norms folded into the convs (the fold runs once, in the warm-up).
  net.eval();
  const Timing fwd = time_it(ctx, o.repeats, [&](vk::Recorder& rec) { net.forward(rec, x); });
  print_line(out, "forward (eval, BN folded)", fwd_flops, fwd, n);
  // Training: batch statistics (and the running-statistics updates) in every norm.
  net.train();
  const Timing fwd_train = time_it(ctx, o.repeats, [&](vk::Recorder& rec) { net.forward(rec, x); });
  print_line(out, "forward (train, batch stats)", fwd_flops, fwd_train, n);

  // Zero targets of the outputs' shapes.
  std::vector<Tensor> targets;
  {
    vk::Recorder rec(ctx);
    const auto y = net.forward(rec, x);
    rec.submit_and_wait();
    for (const Tensor* t : {&y.fine, &y.mid, &y.coarse})
      targets.push_back(
          Tensor::from(ctx, t->shape(), std::vector<float>(size_t(t->numel()), 0.0f), "target"));
  }
  nn::Tape tape(ctx);
  tape.track(net.arena());
  auto train_step = [&](vk::Recorder& rec) {
    tape.clear();
    net.zero_grad(rec);
    const auto y = net.forward(rec, x, &tape);
    const Tensor lf = nn::mse_loss(rec, &tape, y.fine, targets[0]);
    const Tensor lm = nn::mse_loss(rec, &tape, y.mid, targets[1]);
    const Tensor lc = nn::mse_loss(rec, &tape, y.coarse, targets[2]);
    tape.backward(rec, nn::weighted_sum(rec, &tape, nn::weighted_sum(rec, &tape, lf, 1, lm, 1), 1, lc, 1));
  };
  const Timing train = time_it(ctx, o.repeats, train_step);
  print_line(out, "forward + backward (train)", 3 * fwd_flops, train, n);
  {
    // One more step, its device time by shader family (where training time goes besides the convs).
    vk::Recorder rec(ctx);
    train_step(rec);
    rec.submit_and_wait();
    std::map<std::string, std::pair<double, int>> by_family;
    struct PassTotal {
      double ms = 0, bytes = 0;
      int count = 0;
    };
    std::map<std::string, PassTotal> norm_passes;  // the batch norms' dispatches by op and pass
    for (const vk::ProfiledDispatch& e : ctx.profiler()->events()) {
      auto& [ms, count] = by_family[e.shader.substr(0, e.shader.find('/'))];
      ms += e.ms();
      ++count;
      if (e.name.rfind("batch_norm", 0) == 0) {
        PassTotal& t = norm_passes[e.name + " (" + e.shader + ")"];
        t.ms += e.ms();
        t.bytes += e.bytes;
        ++t.count;
      }
    }
    ctx.profiler()->clear();
    out << "  one training step by shader family (device ms, dispatches):";
    for (const auto& [family, v] : by_family)
      out << " " << family << " " << fmt("%.1f", v.first) << " (" << v.second << ")";
    out << "\n";
    // Each norm pass against its memory floor: the bytes it must read and write (the dispatch's count),
    // over its time, next to a large elementwise copy's GB/s below.
    out << "  batch norm passes of that step (device ms, dispatches, MB moved, GB/s):\n";
    for (const auto& [pass, t] : norm_passes)
      out << "    " << pass << std::string(pass.size() < 64 ? 64 - pass.size() : 1, ' ') << fmt("%8.2f", t.ms)
          << " ms " << fmt("%4.0f", t.count) << "x " << fmt("%8.1f", t.bytes * 1e-6) << " MB "
          << fmt("%6.2f", t.ms > 0 ? t.bytes / (t.ms * 1e6) : 0) << " GB/s\n";
  }
  {
    // The floor those passes compare with: y = 1 x + 0 over 64 MiB (read and write, beyond the caches).
    const int64_t count = int64_t(1) << 24;
    const Tensor src = Tensor::from(ctx, {count}, std::vector<float>(size_t(count), 1.0f), "copy.src");
    const Tensor dst = Tensor::empty(ctx, {count}, DType::f32, "copy.dst");
    const Timing tc =
        time_it(ctx, o.repeats, [&](vk::Recorder& rec) { ops::scale_shift(rec, src, dst, 1.0f, 0.0f); });
    out << "  elementwise copy of " << count << " floats: " << fmt("%.2f", tc.device_ms) << " ms "
        << fmt("%.2f", 8.0 * double(count) / (tc.device_ms * 1e6)) << " GB/s\n";
  }
  tape.clear();

  if (!o.no_split) {
    // Each conv alone on its own shapes, by kind: forward, and backward (dx except for the stem, dW, db).
    struct Split {
      double flops = 0, fwd_ms = 0, bwd_ms = 0;
      int count = 0;
    };
    std::map<std::string, Split> split;
    double conv_fwd_ms = 0, conv_bwd_ms = 0;
    for (const backbone::ConvLayerInfo& l : layers) {
      const backbone::ConvUnit& u = *l.unit;
      const Tensor xin =
          Tensor::from(ctx, {n, l.hin, l.win, u.cin()}, random_values(n * l.hin * l.win * u.cin(), 4), "x");
      const Tensor y = Tensor::empty(ctx, {n, l.hout, l.wout, u.cout()}, DType::f32, "y");
      const Tensor b = u.bias() ? u.bias()->value : Tensor();
      const Timing tf = time_it(ctx, o.repeats, [&](vk::Recorder& rec) {
        ops::conv2d_forward(rec, xin, u.weight().value, b, u.params(), y);
      });
      const Tensor dy = Tensor::from(ctx, y.shape(), random_values(y.numel(), 5), "dy");
      const Tensor dx = Tensor::empty(ctx, xin.shape(), DType::f32, "dx");
      const Tensor dw = Tensor::empty(ctx, u.weight().value.shape(), DType::f32, "dw");
      const Tensor db = u.bias() ? Tensor::empty(ctx, b.shape(), DType::f32, "db") : Tensor();
      ops::Conv2dGrads g;
      if (l.name != "conv0.0") g.dx = {dx, false};  // the image gets no gradient
      g.dweight = {dw, false};
      if (u.bias()) g.dbias = {db, false};
      const Timing tb = time_it(ctx, o.repeats, [&](vk::Recorder& rec) {
        ops::conv2d_backward(rec, xin, u.weight().value, u.params(), y, dy, g);
      });
      Split& s = split[backbone::conv_kind_name(l.kind)];
      s.flops += l.flops * double(n);
      s.fwd_ms += tf.device_ms;
      s.bwd_ms += tb.device_ms;
      ++s.count;
      conv_fwd_ms += tf.device_ms;
      conv_bwd_ms += tb.device_ms;
    }
    out << "  per layer type (each conv timed alone; backward = dx + dW + db, FLOPs 2x forward):\n";
    for (const auto& [kind, s] : split)
      out << "    " << kind << std::string(kind.size() < 14 ? 14 - kind.size() : 1, ' ')
          << fmt("%2.0f", s.count) << " convs " << fmt("%7.3f", s.flops / double(n) * 1e-9)
          << " GFLOP/image  fwd " << fmt("%8.2f", s.fwd_ms) << " ms "
          << fmt("%6.2f", s.flops / (s.fwd_ms * 1e-3) * 1e-9) << " GFLOP/s  bwd " << fmt("%8.2f", s.bwd_ms)
          << " ms " << fmt("%6.2f", 2 * s.flops / (s.bwd_ms * 1e-3) * 1e-9) << " GFLOP/s\n";
    out << "    convs alone sum: fwd " << fmt("%.2f", conv_fwd_ms) << " ms, bwd " << fmt("%.2f", conv_bwd_ms)
        << " ms; the rest of the network's time is batch norms, activations, adds, upsamples, losses and "
           "gradient zeroing\n";
  }

  if (o.torch_peer) print_torch_peer(out, o, config, net.arena().numel(), fwd, train);

  // The GEMM at 1024^3 in the same run, for comparison.
  const Tensor a = Tensor::from(ctx, {1024, 1024}, random_values(1024 * 1024, 6), "a");
  const Tensor bm = Tensor::from(ctx, {1024, 1024}, random_values(1024 * 1024, 7), "b");
  const Tensor c = Tensor::empty(ctx, {1024, 1024}, DType::f32, "c");
  const Timing tg = time_it(ctx, o.repeats, [&](vk::Recorder& rec) { ops::gemm(rec, a, bm, c); });
  out << "  gemm 1024^3 (" << ops::gemm_describe(ctx, 1024, 1024, 1024) << ") " << fmt("%.2f", tg.device_ms)
      << " ms " << fmt("%.2f", 2.0 * 1024 * 1024 * 1024 / (tg.device_ms * 1e-3) * 1e-9) << " GFLOP/s\n";
}

}  // namespace uniplane::bench
