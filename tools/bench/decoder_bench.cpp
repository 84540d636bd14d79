#include "tools/bench/decoder_bench.h"

#include <algorithm>
#include <chrono>
#include <functional>
#include <map>
#include <string>

#include "engine/nn/functional_losses.h"
#include "engine/nn/rng.h"
#include "engine/nn/tape.h"
#include "engine/tensor.h"
#include "engine/util/error.h"
#include "engine/vk/context.h"
#include "engine/vk/profiler.h"
#include "engine/vk/recorder.h"
#include "host/decoder/plane_decoder.h"
#include "tools/bench/bench_util.h"

namespace uniplane::bench {

namespace {

struct Timing {
  double wall_ms = 0, device_ms = 0, attention_ms = 0, attention_flops = 0;
  std::map<std::string, double> family_ms;  // the last repeat's device time by shader family
};

bool is_attention(const vk::ProfiledDispatch& e) {
  return e.name.rfind("attention", 0) == 0;
}

// Median over `repeats` after one warm-up; the attention figures and the split from the last repeat.
Timing time_it(vk::Context& ctx, int repeats, const std::function<void(vk::Recorder&)>& record) {
  const auto once = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    vk::Recorder rec(ctx);
    record(rec);
    rec.submit_and_wait();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() * 1e3;
  };
  once();
  std::vector<double> wall, device;
  Timing t;
  for (int r = 0; r < repeats; ++r) {
    ctx.profiler()->clear();
    wall.push_back(once());
    double ms = 0;
    t.attention_ms = t.attention_flops = 0;
    t.family_ms.clear();
    for (const vk::ProfiledDispatch& e : ctx.profiler()->events()) {
      ms += e.ms();
      t.family_ms[e.shader.substr(0, e.shader.find('/'))] += e.ms();
      if (is_attention(e)) {
        t.attention_ms += e.ms();
        t.attention_flops += e.flops;
      }
    }
    device.push_back(ms);
  }
  t.wall_ms = median(wall);  // the last repeat's dispatches stay in the profiler (--profile writes them)
  t.device_ms = median(device);
  return t;
}

std::vector<float> uniform(nn::Rng& rng, int64_t n, double lo, double hi) {
  std::vector<float> v(static_cast<size_t>(n));
  for (float& x : v) x = float(rng.uniform(lo, hi));
  return v;
}

void print_line(std::ostream& out, const std::string& what, double flops, const Timing& t) {
  out << "  " << what << std::string(what.size() < 34 ? 34 - what.size() : 1, ' ')
      << fmt("%10.1f", t.device_ms) << " ms/fragment  " << fmt("%7.2f", flops / (t.device_ms * 1e-3) * 1e-9)
      << " GFLOP/s   attention " << fmt("%9.1f", t.attention_ms) << " ms "
      << fmt("%7.2f", t.attention_ms > 0 ? t.attention_flops / (t.attention_ms * 1e-3) * 1e-9 : 0.0)
      << " GFLOP/s  (wall " << fmt("%.1f", t.wall_ms) << " ms)\n";
  std::vector<std::pair<double, std::string>> families;
  for (const auto& [family, ms] : t.family_ms) families.emplace_back(ms, family);
  std::sort(families.rbegin(), families.rend());
  out << "    by shader family:";
  for (size_t i = 0; i < families.size() && i < 5; ++i)
    out << (i ? ", " : " ") << families[i].second << " " << fmt("%.0f", 100 * families[i].first / t.device_ms)
        << "%";
  out << "\n";
}

void bench_one(vk::Context& ctx, const decoder::PlaneDecoderConfig& config, const std::string& name,
               int64_t nv, const DecoderBenchOptions& o, std::ostream& out) {
  decoder::PlaneDecoder net(config);
  net.materialize(ctx, 1);
  nn::Rng rng(7);
  const float box = 3.84f;
  decoder::DecoderInputs in;
  in.xi = Tensor::from(ctx, {nv, config.embedding_channels},
                       uniform(rng, nv * config.embedding_channels, -1, 1), "xi");
  in.positions = Tensor::from(ctx, {nv, 3}, uniform(rng, nv * 3, 0, box), "positions");
  std::vector<int32_t> rows(static_cast<size_t>(nv));
  for (size_t i = 0; i < rows.size(); ++i) rows[i] = int32_t(i);
  in.key_rows = Tensor::from(ctx, {nv}, rows, "key_rows");
  in.extent = {box, box, box};
  const double flops = net.forward_flops(nv, nv, 0);
  out << name << ": Nv = Nk = " << nv << ", " << config.queries << " queries, " << net.arena().numel()
      << " parameters, " << fmt("%.2f", flops * 1e-9) << " GFLOP forward ("
      << fmt("%.2f", net.attention_flops(nv, 0) * 1e-9) << " in the attention products)\n";

  net.train();  // training-mode forward without a tape: what the tape's run records, minus the tape
  const Timing fwd = time_it(ctx, o.repeats, [&](vk::Recorder& rec) { net.forward(rec, nullptr, in); });
  print_line(out, "forward", flops, fwd);
  if (o.no_backward) return;

  const int64_t nq = config.queries;
  const Tensor zero_mask = Tensor::from(ctx, {nq, nv}, std::vector<float>(size_t(nq * nv), 0.0f), "target");
  const Tensor zero_class = Tensor::from(ctx, {nq, 2}, std::vector<float>(size_t(nq * 2), 0.0f), "target");
  nn::Tape tape(ctx);
  tape.track(net.arena());
  tape.track(in.xi);
  const Timing train = time_it(ctx, o.repeats, [&](vk::Recorder& rec) {
    tape.clear();
    net.zero_grad(rec);
    const decoder::DecoderOutputs y = net.forward(rec, &tape, in);
    Tensor loss;
    for (const decoder::DecoderPrediction& p : y.predictions) {
      const Tensor l = nn::weighted_sum(rec, &tape, nn::mse_loss(rec, &tape, p.mask_logits, zero_mask), 1,
                                        nn::mse_loss(rec, &tape, p.class_logits, zero_class), 1);
      loss = loss.defined() ? nn::weighted_sum(rec, &tape, loss, 1, l, 1) : l;
    }
    tape.backward(rec, loss);
  });
  tape.clear();
  print_line(out, "forward + backward", 3 * flops, train);
}

}  // namespace

void run_decoder_bench(vk::Context& ctx, const DecoderBenchOptions& o, std::ostream& out) {
  if (!ctx.profiler()) throw Error("bench decoder: the context needs profiling on for kernel timestamps");
  if (o.repeats < 1) throw Error("bench decoder: --repeats must be >= 1");
  if (o.presets.empty() || o.voxels.empty())
    throw Error("bench decoder: give at least one preset and voxel count");
  for (int64_t nv : o.voxels)
    if (nv < 1 || nv > (int64_t(1) << 24))
      throw Error("bench decoder: --voxels " + std::to_string(nv) + " is outside [1, 2^24]");
  out << "bench decoder: device time (timestamps, dispatches serialised), median of " << o.repeats << " on "
      << ctx.caps().name << "\n";
  for (const std::string& name : o.presets) {
    const decoder::PlaneDecoderConfig config = decoder::load_plane_decoder_config(name);
    for (int64_t nv : o.voxels) bench_one(ctx, config, name, nv, o, out);
  }
}

}  // namespace uniplane::bench
