#include "tools/bench/bench_util.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "engine/vk/profiler.h"

namespace uniplane::bench {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

double max_rel_err(const std::vector<float>& got, const std::vector<float>& want) {
  double scale = 0, err = 0;
  for (size_t i = 0; i < want.size() && i < got.size(); ++i) {
    scale = std::max(scale, double(std::abs(want[i])));
    err = std::max(err, double(std::abs(got[i] - want[i])));
  }
  return got.size() == want.size() ? err / std::max(scale, 1e-30) : INFINITY;
}

ProfiledTiming time_profiled(vk::Context& ctx, int repeats, const std::function<void()>& run) {
  run();  // warm-up: pipelines, first touch
  std::vector<double> wall, gpu;
  ProfiledTiming t;
  for (int r = 0; r < repeats; ++r) {
    ctx.profiler()->clear();
    const auto t0 = std::chrono::steady_clock::now();
    run();
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    double ms = 0, flops = 0, bytes = 0;
    t.last.clear();
    for (const vk::ProfiledDispatch& e : ctx.profiler()->events()) {
      t.last.emplace_back(e.name, e.ms());
      ms += e.ms();
      flops += e.flops;
      bytes += e.bytes;
    }
    gpu.push_back(ms);
    t.flops = flops;
    t.bytes = bytes;
  }
  t.wall_ms = median(wall);
  t.gpu_ms = median(gpu);
  return t;
}

}  // namespace uniplane::bench
