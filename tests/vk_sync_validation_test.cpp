// The validation layer's optional checks:
//  - the test device runs synchronisation validation: two fills of one buffer recorded without a barrier
//    between them are reported as a write-after-write hazard (so the suite's silence means something),
//    while the engine's recorder, which inserts the barrier, stays silent on the same work;
//  - GPU-assisted validation (ContextOptions::validation_features.gpu_assisted, an owned instance) on a
//    few ops: a GEMM, a row softmax, a fill and a copy run under instrumented shaders with no message
//    (descriptor-pool binding: the layer's instrumentation does not follow push descriptors).
#include <gtest/gtest.h>

#include <mutex>
#include <random>

#include "engine/ops/basic.h"
#include "engine/ops/gemm.h"
#include "engine/ops/softmax.h"
#include "engine/tensor.h"
#include "engine/vk/buffer.h"
#include "engine/vk/context.h"
#include "engine/vk/recorder.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::TestDevice;

std::vector<float> random_vector(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

// Not a VkTest: it provokes a message on purpose and checks that it came.
TEST(SyncValidation, AnUnorderedWriteAfterWriteIsReported) {
  TestDevice& dev = TestDevice::get();
  if (!dev.validation_features().synchronization)
    GTEST_SKIP() << "synchronisation validation is off (UNIPLANE_TEST_SYNC_VALIDATION=0)";
  const Tensor t = Tensor::empty(dev.ctx(), {256}, DType::u32, "hazard");
  const VkBuffer b = t.buffer()->handle();
  size_t first = dev.message_count();
  dev.ctx().run_once(
      [&](VkCommandBuffer cmd) {
        vkCmdFillBuffer(cmd, b, t.offset(), 1024, 1);
        vkCmdFillBuffer(cmd, b, t.offset(), 1024, 2);  // no barrier between the two writes
      },
      "two unordered fills");
  const auto msgs = dev.messages_since(first);
  ASSERT_FALSE(msgs.empty()) << "synchronisation validation did not report the hazard";
  EXPECT_NE(msgs.front().find("SYNC-HAZARD-WRITE-AFTER-WRITE"), std::string::npos) << msgs.front();

  // The same two writes through the recorder: it orders them, and the layer is silent.
  first = dev.message_count();
  vk::Recorder rec(dev.ctx());
  rec.fill({t.buffer(), t.offset(), 1024}, 1);
  rec.fill({t.buffer(), t.offset(), 1024}, 2);
  rec.submit_and_wait();
  EXPECT_TRUE(dev.messages_since(first).empty()) << dev.messages_since(first).front();
  EXPECT_EQ(t.download<uint32_t>()[0], 2u);
}

TEST(GpuAssistedValidation, OpsRunSilentlyUnderInstrumentedShaders) {
  std::mutex mutex;
  std::vector<std::string> messages;
  vk::ContextOptions o;
  o.validation = true;
  o.validation_features.gpu_assisted = true;
  // The layer's GPU-assisted instrumentation reads push descriptors as uninitialised (and the
  // instrumented dispatch then computes nothing), so this context binds through descriptor pools.
  o.use_push_descriptors = false;
  o.on_message = [&](vk::MessageSeverity s, std::string_view m) {
    if (s != vk::MessageSeverity::warning && s != vk::MessageSeverity::error) return;
    std::lock_guard<std::mutex> lock(mutex);
    messages.emplace_back(m);
  };
  {
    vk::Context ctx(o);
    const Tensor a = Tensor::from(ctx, {33, 20}, random_vector(33 * 20, 1), "A");
    const Tensor b = Tensor::from(ctx, {20, 17}, random_vector(20 * 17, 2), "B");
    const Tensor c = Tensor::empty(ctx, {33, 17}, DType::f32, "C");
    const Tensor s = Tensor::empty(ctx, {33, 17}, DType::f32, "S");
    const Tensor z = Tensor::empty(ctx, {33, 17}, DType::f32, "Z");
    vk::Recorder rec(ctx);
    ops::gemm(rec, a, b, c);
    ops::softmax_rows(rec, c, s);
    ops::fill(rec, z, 0.5f);
    ops::copy(rec, s, z);
    rec.submit_and_wait();
    const std::vector<float> sm = z.download<float>();
    float row = 0;
    for (int j = 0; j < 17; ++j) row += sm[size_t(j)];
    EXPECT_NEAR(row, 1.0f, 1e-5f);
  }
  for (const auto& m : messages) ADD_FAILURE() << "[gpu-assisted validation] " << m;
}

}  // namespace
}  // namespace uniplane
