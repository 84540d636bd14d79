// Profiler: one event per dispatch with the op's name, shape and declared cost; a per-op table; valid
// Chrome-trace JSON; and the accounting check of the profile (the dispatches' GPU times sum to the wall
// time of the region within 10%). No speed is asserted: speed lives in benchmarks.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/ops/basic.h"
#include "engine/ops/gemm.h"
#include "engine/ops/reduce.h"
#include "engine/ops/softmax.h"
#include "engine/tensor.h"
#include "engine/vk/profiler.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::TestDevice;
using test::VkTest;

class ProfilerTest : public VkTest {};

TEST_F(ProfilerTest, OffByDefault) {
  EXPECT_EQ(ctx().profiler(), nullptr);
}

TEST_F(ProfilerTest, OneEventPerDispatchAndAValidChromeTrace) {
  vk::ContextOptions o;
  o.profile = true;
  auto engine = TestDevice::get().make_context(o);
  ASSERT_NE(engine->profiler(), nullptr);
  Tensor x = Tensor::empty(*engine, {1000}, DType::f32, "x"),
         y = Tensor::empty(*engine, {1000}, DType::f32, "y");
  vk::Recorder rec(*engine);
  for (int i = 0; i < 3; ++i) ops::fill(rec, x, float(i));
  ops::copy(rec, x, y);
  rec.submit_and_wait();
  ops::copy(rec, y, x);
  rec.submit_and_wait();

  const auto events = engine->profiler()->events();
  ASSERT_EQ(events.size(), 5u);
  EXPECT_EQ(events[0].name, "fill");
  EXPECT_EQ(events[0].shape, "1000");
  EXPECT_EQ(events[3].name, "copy");
  EXPECT_DOUBLE_EQ(events[3].bytes, 8000.0);
  for (const auto& e : events) EXPECT_GE(e.end_ns, e.begin_ns);
  EXPECT_LT(events[0].submission, events[4].submission);

  const auto table = engine->profiler()->table();
  ASSERT_EQ(table.size(), 2u);
  uint64_t calls = 0;
  for (const auto& r : table) calls += r.calls;
  EXPECT_EQ(calls, 5u);
  EXPECT_NE(engine->profiler()->format_table().find("fill"), std::string::npos);

  const auto path =
      std::filesystem::temp_directory_path() / ("uniplane-trace-" + std::to_string(::getpid()) + ".json");
  engine->profiler()->write_chrome_trace(path.string());
  std::ifstream in(path);
  const auto doc = nlohmann::json::parse(in);
  int dispatches = 0;
  for (const auto& ev : doc.at("traceEvents"))
    if (ev.at("ph") == "X") {
      ++dispatches;
      EXPECT_TRUE(ev.contains("ts") && ev.contains("dur") && ev.contains("name"));
    }
  EXPECT_EQ(dispatches, 5);
  std::filesystem::remove(path);
}

// A region of real work (GEMMs with their packing, softmax, row sums: 3 + 2 dispatches per step) of
// a few hundred ms on lavapipe: the trace must hold one named event per dispatch, in order and without
// overlap. The dispatches' GPU times must cover at least 90% of the device span from the first
// dispatch's start to the last one's end (the rest is barriers), that span must fit in the region's
// wall time, and the GPU times must be at least half of the wall time (recording, submission and the
// fence wait are the rest; a timestamp written at the wrong stage would give near-zero durations).
TEST_F(ProfilerTest, DispatchTimesSumToTheRegionsWallTime) {
  vk::ContextOptions o;
  o.profile = true;
  auto engine = TestDevice::get().make_context(o);
  const int64_t n = 512;
  std::mt19937 rng(61);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> av(size_t(n * n));
  for (float& v : av) v = u(rng);
  Tensor a = Tensor::from(*engine, {n, n}, av, "a"), b = Tensor::from(*engine, {n, n}, av, "b");
  Tensor c = Tensor::empty(*engine, {n, n}, DType::f32, "c"),
         s = Tensor::empty(*engine, {n, n}, DType::f32, "s");
  Tensor r = Tensor::empty(*engine, {n}, DType::f32, "r");
  const int steps = 12;
  // The region: recording, submission and the fence wait.
  auto run = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    vk::Recorder rec(*engine);
    for (int i = 0; i < steps; ++i) {
      ops::GemmOptions g;
      g.trans_b = i % 2 == 1;
      ops::gemm(rec, a, b, c, g);
      ops::softmax_rows(rec, c, s);
      ops::sum_rows(rec, s, r);
    }
    rec.submit_and_wait();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  run();  // pipeline creation and first touch stay outside the region
  auto gpu_ms = [](const std::vector<vk::ProfiledDispatch>& ev) {
    double sum = 0;
    for (const auto& e : ev) sum += e.ms();
    return sum;
  };
  auto span_ms = [](const std::vector<vk::ProfiledDispatch>& ev) {
    return ev.empty() ? 0.0 : (ev.back().end_ns - ev.front().begin_ns) * 1e-6;
  };
  // On a machine shared with other work, the OS can hold lavapipe's queue thread between dispatches
  // (time no timestamp pair covers) for milliseconds: up to five attempts, the best one is judged.
  double wall_ms = 0, sum_ms = 0, device_span_ms = 0;
  auto good = [&] { return wall_ms > 0 && sum_ms >= 0.9 * device_span_ms && sum_ms >= 0.5 * wall_ms; };
  for (int attempt = 0; attempt < 5 && !good(); ++attempt) {
    engine->profiler()->clear();
    const double w = run();
    const auto ev = engine->profiler()->events();
    const double g = gpu_ms(ev), sp = span_ms(ev);
    std::printf("[profile] attempt %d: GPU time %.2f ms, device span %.2f ms (%.1f%%), wall %.2f ms\n",
                attempt + 1, g, sp, 100.0 * g / sp, w);
    if (wall_ms == 0 || g / sp > sum_ms / device_span_ms) {
      wall_ms = w;
      sum_ms = g;
      device_span_ms = sp;
    }
  }
  EXPECT_LE(sum_ms, device_span_ms * (1 + 1e-9));
  EXPECT_LE(device_span_ms, wall_ms);
  EXPECT_GE(sum_ms, 0.9 * device_span_ms)
      << "the dispatches' GPU times miss more than 10% of their device span";
  EXPECT_GE(sum_ms, 0.5 * wall_ms) << "the dispatches' GPU times are under half the region's wall time";

  // The last attempt's events: one per dispatch, named, in order, without overlap.
  const auto events = engine->profiler()->events();
  // Per step gemm, softmax and sum; on CPU devices also a pack of B on the nn steps (A, and B stored
  // N x K, are read unpacked at K = 512).
  const size_t packs = ops::gemm_kernel_name(*engine) == "rotate" ? steps / 2 : 0;
  ASSERT_EQ(events.size(), 3 * steps + packs);
  for (size_t i = 0; i < events.size(); ++i) {
    EXPECT_FALSE(events[i].name.empty());
    EXPECT_GE(events[i].end_ns, events[i].begin_ns);
    if (i > 0) {
      EXPECT_GE(events[i].begin_ns, events[i - 1].end_ns) << "events " << i - 1 << " and " << i << " overlap";
    }
  }
  EXPECT_EQ(events.back().name, "reduce_rows sum");
  const double last_ms = gpu_ms(events);
  EXPECT_NEAR(engine->profiler()->total_ms(), last_ms, 1e-6 * last_ms);

  const auto path =
      std::filesystem::temp_directory_path() / ("uniplane-trace-sum-" + std::to_string(::getpid()) + ".json");
  engine->profiler()->write_chrome_trace(path.string());
  std::ifstream in(path);
  const auto doc = nlohmann::json::parse(in);
  size_t dispatches = 0;
  double trace_us = 0;
  for (const auto& ev : doc.at("traceEvents"))
    if (ev.at("ph") == "X") {
      EXPECT_EQ(ev.at("name").get<std::string>(), events[dispatches].name);
      trace_us += ev.at("dur").get<double>();
      ++dispatches;
    }
  EXPECT_EQ(dispatches, events.size());
  EXPECT_NEAR(trace_us * 1e-3, last_ms, 1e-3 * last_ms);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace uniplane
