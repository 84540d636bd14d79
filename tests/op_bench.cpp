// op_bench: the bench rows of the op harness's families (tests/ops/families.cpp), from the same
// declarations as their tests: per bench case the median device time of the forward (and of an explicit
// backward) over --repeats runs, with GFLOP/s and GB/s from the FLOPs and bytes the case declares.
//   op_bench [--family NAME] [--repeats N] [--device D]
// Exits 2 on a bad argument, 1 if a case fails.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "engine/tensor.h"
#include "engine/vk/context.h"
#include "engine/vk/recorder.h"
#include "tests/ops/families.h"
#include "tests/support/op_harness.h"
#include "tools/bench/bench_util.h"

namespace {

using namespace uniplane;

struct BenchRow {
  double forward_ms = 0, backward_ms = 0;  // medians of the summed device time; backward 0 if none
};

// ctx must have the profiler on. The backward is timed for explicit backwards only (a tape's would include
// the tape's own gradient fills).
BenchRow bench_case(vk::Context& ctx, const test::OpCase& c, int repeats) {
  const std::vector<Tensor> x = test::upload_inputs(ctx, c, test::draw_inputs(c));
  BenchRow row;
  std::vector<Tensor> y;
  row.forward_ms = bench::time_profiled(ctx, repeats, [&] {
                     vk::Recorder rec(ctx);
                     y = c.forward(rec, nullptr, x);
                     rec.submit_and_wait();
                   }).gpu_ms;
  if (c.backward_via == test::OpCase::Backward::explicit_op) {
    const Tensor dy = test::upstream_gradient(ctx, c, y[0]);
    row.backward_ms = bench::time_profiled(ctx, repeats, [&] {
                        vk::Recorder rec(ctx);
                        c.backward(rec, x, y, dy);
                        rec.submit_and_wait();
                      }).gpu_ms;
  }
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

std::string rate(double amount, double ms) {
  return ms > 0 && amount > 0 ? uniplane::bench::fmt("%8.2f", amount / (ms * 1e6)) : "       -";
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
    std::printf("%-20s %-30s %9s %8s %8s %9s %8s %8s\n", "family", "case", "fwd ms", "GFLOP/s", "GB/s",
                "bwd ms", "GFLOP/s", "GB/s");
    for (const test::OpFamily& f : test::op_families()) {
      if (!o.family.empty() && f.name != o.family) continue;
      found = true;
      for (const test::OpCase& c : f.bench_cases()) {
        if (c.supported && !c.supported(ctx)) continue;
        const BenchRow r = bench_case(ctx, c, o.repeats);
        std::printf("%-20s %-30s %9.3f %s %s", f.name.c_str(), c.name.c_str(), r.forward_ms,
                    rate(c.flops, r.forward_ms).c_str(), rate(c.bytes, r.forward_ms).c_str());
        if (r.backward_ms > 0)
          std::printf(" %9.3f %s %s", r.backward_ms, rate(c.backward_flops, r.backward_ms).c_str(),
                      rate(c.backward_bytes, r.backward_ms).c_str());
        std::printf("\n");
      }
    }
    if (!found) return usage("no op family '" + o.family + "'");
  } catch (const std::exception& e) {
    std::cerr << "op_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
