#include "tools/bench/attention_bench.h"

#include <algorithm>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "engine/ops/attention.h"
#include "engine/tensor.h"
#include "engine/util/error.h"
#include "engine/vk/context.h"
#include "engine/vk/memory.h"
#include "engine/vk/profiler.h"
#include "engine/vk/recorder.h"
#include "tools/bench/bench_util.h"

namespace uniplane::bench {

namespace {

struct PathResult {
  ProfiledTiming fwd, bwd;
  double fwd_temp_mb = 0, bwd_temp_mb = 0;
  std::vector<float> out, dq, dk, dv;
};

// Device memory the recording holds beyond the caller's tensors: the op's temporaries stay alive in the
// recorder until the submit completes, so the used bytes after recording minus before are their total.
struct TempMeter {
  vk::Context& ctx;
  uint64_t before = 0, peak = 0;
  void start() { before = ctx.memory().stats().used_bytes; }
  void stop() { peak = std::max(peak, ctx.memory().stats().used_bytes - before); }
};

}  // namespace

AttentionBenchShape parse_attention_shape(const std::string& text) {
  AttentionBenchShape s;
  long long c = 0, h = 0, q = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lld:%lld:%lld%c", &c, &h, &q, &tail) != 3 || c < 1 || h < 1 || q < 1)
    throw Error("bench attention: shape '" + text +
                "' must be C:HEADS:NQ with positive numbers, e.g. 256:8:100");
  s.channels = c;
  s.heads = h;
  s.queries = q;
  return s;
}

int run_attention_bench(vk::Context& ctx, const AttentionBenchOptions& o, std::ostream& out) {
  const std::string op = "bench attention: ";
  if (o.repeats < 1) throw Error(op + "repeats must be >= 1");
  if (!(o.mask_density >= 0 && o.mask_density <= 1)) throw Error(op + "mask density must be in [0, 1]");
  if (!ctx.profiler()) throw Error(op + "the context needs profiling on for kernel timestamps");
  for (const int64_t nk : o.keys)
    if (nk < 1) throw Error(op + "key counts must be >= 1");
  out << "attention on " << ctx.caps().name << " (fused kernel "
      << (ops::attention_fused_supported(ctx) ? "supported" : "NOT supported: both rows run unfused")
      << "), random mask with " << o.mask_density * 100 << "% of the bits set, median of " << o.repeats
      << "\n";
  out << "  FLOPs: forward 4 Nq Nk C (QK^T and PV); backward 10 Nq Nk C (QK^T, dO V^T, P^T dO, dS K, dS^T Q; "
         "the fused kernel recomputes QK^T and dO V^T in both of its passes, not counted). ms = summed "
         "kernel time; temp MB = device memory of the path's temporaries\n";
  out << "  shape (C/heads/Nq)     Nk  path    | fwd ms  GFLOP/s  temp MB | bwd ms  GFLOP/s  temp MB | chunks"
         " | max rel err vs unfused\n";
  bool ok = true;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1), unit(0, 1);
  for (const std::string& text : o.shapes) {
    const AttentionBenchShape s = parse_attention_shape(text);
    for (const int64_t nk : o.keys) {
      const int64_t nq = s.queries, c = s.channels, words = (nk + 31) / 32;
      std::vector<float> qv(size_t(nq * c)), kv(size_t(nk * c)), vv(size_t(nk * c)), dov(size_t(nq * c));
      for (auto* v : {&qv, &kv, &vv, &dov})
        for (float& x : *v) x = u(rng);
      std::vector<uint32_t> mv(size_t(nq * words), 0u);
      for (int64_t i = 0; i < nq; ++i)
        for (int64_t j = 0; j < nk; ++j)
          if (unit(rng) < o.mask_density) mv[size_t(i * words + j / 32)] |= 1u << (j % 32);
      const Tensor q = Tensor::from(ctx, {nq, c}, qv, "q"), k = Tensor::from(ctx, {nk, c}, kv, "k"),
                   v = Tensor::from(ctx, {nk, c}, vv, "v"), dout = Tensor::from(ctx, {nq, c}, dov, "dout"),
                   mask = Tensor::from(ctx, {nq, words}, mv, "mask");
      const Tensor t_out = Tensor::empty(ctx, {nq, c}, DType::f32, "out"),
                   lse = Tensor::empty(ctx, {s.heads, nq}, DType::f32, "lse"),
                   dq = Tensor::empty(ctx, {nq, c}, DType::f32, "dq"),
                   dk = Tensor::empty(ctx, {nk, c}, DType::f32, "dk"),
                   dv = Tensor::empty(ctx, {nk, c}, DType::f32, "dv");
      std::vector<PathResult> results;
      const std::vector<ops::AttentionKernel> kernels =
          o.unfused ? std::vector{ops::AttentionKernel::fused, ops::AttentionKernel::unfused}
                    : std::vector{ops::AttentionKernel::fused};
      for (const ops::AttentionKernel kernel : kernels) {
        ops::AttentionOptions ao;
        ao.heads = s.heads;
        ao.kernel = kernel;
        PathResult r;
        TempMeter mf{ctx}, mb{ctx};
        r.fwd = time_profiled(ctx, o.repeats, [&] {
          vk::Recorder rec(ctx);
          mf.start();
          ops::attention_forward(rec, q, k, v, mask, t_out, lse, ao);
          mf.stop();
          rec.submit_and_wait();
        });
        r.bwd = time_profiled(ctx, o.repeats, [&] {
          vk::Recorder rec(ctx);
          mb.start();
          ops::attention_backward(rec, q, k, v, mask, t_out, lse, dout,
                                  {{dq, false}, {dk, false}, {dv, false}}, ao);
          mb.stop();
          rec.submit_and_wait();
        });
        r.fwd_temp_mb = double(mf.peak) / (1 << 20);
        r.bwd_temp_mb = double(mb.peak) / (1 << 20);
        r.out = t_out.download<float>();
        r.dq = dq.download<float>();
        r.dk = dk.download<float>();
        r.dv = dv.download<float>();
        results.push_back(std::move(r));
      }
      const double fwd_flops = 4.0 * double(nq) * double(nk) * double(c), bwd_flops = 2.5 * fwd_flops;
      const auto chunking = ops::attention_chunking(ctx, nq, nk, {s.heads});
      for (size_t p = 0; p < results.size(); ++p) {
        const PathResult& r = results[p];
        char head[64];
        std::snprintf(head, sizeof head, "  %4lld/%d/%-4lld %12lld  %-7s |", (long long)c, int(s.heads),
                      (long long)nq, (long long)nk, p == 0 ? "fused" : "unfused");
        out << head << fmt("%7.2f", r.fwd.gpu_ms) << fmt("%9.2f", fwd_flops / (r.fwd.gpu_ms * 1e6))
            << fmt("%9.3f", r.fwd_temp_mb) << " |" << fmt("%7.2f", r.bwd.gpu_ms)
            << fmt("%9.2f", bwd_flops / (r.bwd.gpu_ms * 1e6)) << fmt("%9.3f", r.bwd_temp_mb) << " |";
        if (p == 0)
          out << fmt("%7.0f", double(chunking.chunks)) << " |";
        else
          out << "      - |";
        if (p == 1) {
          const PathResult& f = results[0];
          const double err = std::max({max_rel_err(f.out, r.out), max_rel_err(f.dq, r.dq),
                                       max_rel_err(f.dk, r.dk), max_rel_err(f.dv, r.dv)});
          out << fmt(" %.2e", err);
          ok = ok && err <= 1e-3;
        }
        out << "\n";
      }
    }
  }
  return ok ? 0 : 1;
}

}  // namespace uniplane::bench
