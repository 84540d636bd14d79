// op_bench: the bench rows of the op harness's families (tests/ops/<family>.cpp), from the same
// declarations as their tests: per bench case the median device time of the forward (and of an explicit
// backward) over --repeats runs, with GFLOP/s and GB/s from the FLOPs and bytes the case declares (where it
// declares none: those its dispatches declare to the profiler), the device memory of the op's temporaries,
// and the case's CPU peer (median ms, and its time over the device's: > 1 the device is faster).
//   op_bench [--family NAME] [--repeats N] [--device D]
// Exits 2 on a bad argument, 1 if a case fails.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "engine/tensor.h"
#include "engine/vk/context.h"
#include "engine/vk/memory.h"
#include "engine/vk/recorder.h"
#include "tests/ops/families.h"
#include "tests/support/op_harness.h"
#include "tools/bench/bench_util.h"

namespace {

using namespace uniplane;

struct Pass {
  double ms = 0, flops = 0, bytes = 0, temp_mb = 0;  // ms: median of the summed device time
};
struct BenchRow {
  Pass forward, backward;  // backward.ms 0 if none
  std::vector<test::OpCase::PeerTiming> peers;
};

// Device memory a recording allocates: the op's temporaries stay alive in the recorder until the submit
// completes, so the bytes in use after recording less those before are their total, with the outputs
// where they take new memory (small ones come from blocks already in use). The largest over the timed
// repeats; the warm-up's first-use allocations (a case's constants) are not the op's.
struct TempMeter {
  vk::Context& ctx;
  uint64_t before = 0;
  int runs = 0;
  double peak_mb = 0;
  void start() { before = ctx.memory().stats().used_bytes; }
  void stop() {
    if (runs++ == 0) return;
    peak_mb = std::max(peak_mb, (double(ctx.memory().stats().used_bytes) - double(before)) / (1 << 20));
  }
};

Pass pass(const bench::ProfiledTiming& t, double declared_flops, double declared_bytes, const TempMeter& m) {
  return {t.gpu_ms, declared_flops > 0 ? declared_flops : t.flops,
          declared_bytes > 0 ? declared_bytes : t.bytes, m.peak_mb};
}

// ctx must have the profiler on. The backward is timed for explicit backwards only (a tape's would include
// the tape's own gradient fills).
BenchRow bench_case(vk::Context& ctx, const test::OpCase& c, int repeats) {
  const std::vector<std::vector<float>> values = test::draw_inputs(c);
  const std::vector<Tensor> x = test::upload_inputs(ctx, c, values);
  BenchRow row;
  std::vector<Tensor> y;
  TempMeter mf{ctx}, mb{ctx};
  row.forward = pass(bench::time_profiled(ctx, repeats,
                                          [&] {
                                            vk::Recorder rec(ctx);
                                            mf.start();
                                            y = c.forward(rec, nullptr, x);
                                            mf.stop();
                                            rec.submit_and_wait();
                                          }),
                     c.flops, c.bytes, mf);
  if (c.backward_via == test::OpCase::Backward::explicit_op) {
    const Tensor dy = test::upstream_gradient(ctx, c, y[0]);
    row.backward = pass(bench::time_profiled(ctx, repeats,
                                             [&] {
                                               vk::Recorder rec(ctx);
                                               mb.start();
                                               const std::vector<Tensor> dx = c.backward(rec, x, y, dy);
                                               mb.stop();
                                               rec.submit_and_wait();
                                             }),
                        c.backward_flops, c.backward_bytes, mb);
  }
  if (c.cpu_peer) row.peers = c.cpu_peer(values, repeats);
  return row;
}

struct Options {
  std::string family;  // empty: all
  int repeats = 5;
  std::string device;
};

int usage(const std::string& why) {
  std::cerr << "op_bench: " << why << "\nusage: op_bench [--family NAME] [--repeats N] [--device D]\n";
  return 2;
}

std::string rate(const char* format, double amount, double ms) {
  return ms > 0 && amount > 0 ? uniplane::bench::fmt(format, amount / (ms * 1e6)) : "       -";
}

std::string columns(const Pass& p) {
  return uniplane::bench::fmt("%9.3f", p.ms) + " " + rate("%8.2f", p.flops, p.ms) + " " +
         rate("%7.2f", p.bytes, p.ms) + " " + uniplane::bench::fmt("%8.3f", p.temp_mb);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage("'" + a + "' needs a value");
    const std::string v = argv[++i];
    if (a == "--family") {
      o.family = v;
    } else if (a == "--repeats") {
      o.repeats = std::atoi(v.c_str());
      if (o.repeats < 1) return usage("--repeats must be a positive integer, got '" + v + "'");
    } else if (a == "--device") {
      o.device = v;
    } else {
      return usage("unknown option '" + a + "'");
    }
  }
  try {
    vk::ContextOptions co;
    co.profile = true;
    co.device = o.device;
    vk::Context ctx(co);
    bool found = o.family.empty();
    std::printf("%-16s %-34s %9s %8s %7s %8s %9s %8s %7s %8s\n", "family", "case", "fwd ms", "GFLOP/s",
                "GB/s", "temp MB", "bwd ms", "GFLOP/s", "GB/s", "temp MB");
    for (const test::OpFamily& f : test::op_families()) {
      if (!o.family.empty() && f.name != o.family) continue;
      found = true;
      for (const test::OpCase& c : f.bench_cases()) {
        if (c.supported && !c.supported(ctx)) continue;
        const BenchRow r = bench_case(ctx, c, o.repeats);
        std::printf("%-16s %-34s %s", f.name.c_str(), c.name.c_str(), columns(r.forward).c_str());
        if (r.backward.ms > 0) std::printf(" %s", columns(r.backward).c_str());
        std::printf("\n");
        for (const test::OpCase::PeerTiming& p : r.peers) {
          std::printf("%-16s   CPU %-30s %9.3f (device %.2fx)", "", p.name.c_str(), p.forward_ms,
                      p.forward_ms / r.forward.ms);
          if (p.backward_ms > 0 && r.backward.ms > 0)
            std::printf("   backward %9.3f (device %.2fx)", p.backward_ms, p.backward_ms / r.backward.ms);
          std::printf("\n");
        }
      }
    }
    if (!found) return usage("no op family '" + o.family + "'");
  } catch (const std::exception& e) {
    std::cerr << "op_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
