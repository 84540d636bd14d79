// Faults injected into the engine, and how it survives them:
//  - out of device memory: MemoryOptions::fail_block_request makes the k-th VkDeviceMemory block request
//    fail with VK_ERROR_OUT_OF_DEVICE_MEMORY. For every k a clean run makes (a GEMM with its uploads and
//    download through the staging path; a whole tiny fragment: synthetic render, model, backbone, U-Net
//    and decoder; a training step: forward with the tape, targets, losses, backward and AdamW), the run fails
//    with a VulkanError naming vkAllocateMemory, the result and the buffer, nothing stays allocated once the
//    error has unwound (the memory counters are back to zero), and running again on the same context succeeds
//    with the clean run's bytes;
//  - a submission that outlives ContextOptions::fence_timeout_ms: the wait ends with a VulkanError
//    (VK_TIMEOUT) naming the submission's dispatches instead of blocking, the context says it is
//    stalled, and once the device has finished, everything is torn down without a validation message.
#include <gtest/gtest.h>

#include <cstring>
#include <iostream>
#include <random>

#include "engine/nn/optimizer.h"
#include "engine/ops/gemm.h"
#include "engine/tensor.h"
#include "engine/vk/context.h"
#include "engine/vk/recorder.h"
#include "engine/vk/vk_check.h"
#include "host/pipeline/pipeline.h"
#include "host/pipeline/synth_fragment.h"
#include "host/synth/scene_generator.h"
#include "host/training/fragment_targets.h"
#include "host/training/losses.h"
#include "tests/support/test_device.h"
#include "tests/support/tiny_training.h"

namespace uniplane {
namespace {

using test::TestDevice;

class FaultInjection : public test::VkTest {};

std::vector<float> random_vector(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

// C = A B of a 64x48 and a 48x40 matrix, uploaded and read back.
std::vector<float> run_gemm(vk::Context& ctx) {
  const Tensor a = Tensor::from(ctx, {64, 48}, random_vector(64 * 48, 1), "A");
  const Tensor b = Tensor::from(ctx, {48, 40}, random_vector(48 * 40, 2), "B");
  const Tensor c = Tensor::empty(ctx, {64, 40}, DType::f32, "C");
  vk::Recorder rec(ctx);
  ops::gemm(rec, a, b, c);
  rec.submit_and_wait();
  return c.download<float>();
}

// One tiny synthetic fragment through the eval forward: its finest normals and embeddings.
std::vector<float> run_tiny_fragment(vk::Context& ctx) {
  const pipeline::FragmentInputs in =
      pipeline::synth_fragment(ctx, pipeline::SynthFragmentOptions::tiny()).inputs;
  pipeline::PipelineModel model(pipeline::PipelineConfig::preset("tiny"));
  model.materialize(ctx, 4);
  const pipeline::FragmentOutputs y = pipeline::run_fragment(ctx, model, in);
  std::vector<float> out = y.normal.download<float>();
  const std::vector<float> e = y.embedding.download<float>();
  out.insert(out.end(), e.begin(), e.end());
  return out;
}

// One training step of the tiny preset on a rendered fragment: forward with the tape, targets, every
// loss, backward and AdamW; the updated parameters and the loss.
std::vector<float> run_training_step(vk::Context& ctx) {
  namespace tr = host::training;
  pipeline::SynthFragmentOptions so = pipeline::SynthFragmentOptions::tiny();
  so.scene_seed = 5;
  const pipeline::FragmentInputs in = pipeline::synth_fragment(ctx, so).inputs;
  const host::synth::SynthScene scene = host::synth::generate_scene(so.scene_seed);
  pipeline::PipelineModel model(pipeline::PipelineConfig::preset("tiny"));
  model.materialize(ctx, 7);
  const pipeline::RunOptions ro = test::teacher_forced_tiny_run();
  nn::AdamW adamw(model.arena(), nn::AdamWOptions{});
  nn::Tape tape(ctx);
  tape.track(model.arena());
  const pipeline::FragmentOutputs y = pipeline::run_fragment(ctx, model, in, ro, &tape);
  const tr::FragmentTargets t = tr::fragment_targets(scene, in, y);
  vk::Recorder rec(ctx);
  model.zero_grad(rec);
  const tr::FragmentLoss loss = tr::fragment_loss(ctx, rec, &tape, tr::loss_inputs(y), t, tr::LossOptions{});
  tape.backward(rec, loss.total);
  adamw.step(rec, 1e-3);
  rec.submit_and_wait();
  std::vector<float> out = model.arena().values().download<float>();
  out.push_back(float(loss.read().total));
  return out;
}

template <typename Run>
void sweep_out_of_memory(const char* what, vk::ContextOptions options, Run run) {
  std::vector<float> clean;
  uint64_t requests = 0;
  {
    auto ctx = TestDevice::get().make_context(options);
    clean = run(*ctx);
    requests = ctx->memory().stats().block_requests;
  }
  ASSERT_GT(requests, 1u) << what << " must ask for several blocks for the sweep to mean something";
  uint64_t survived = 0;
  for (uint64_t k = 1; k <= requests; ++k) {
    SCOPED_TRACE(std::string(what) + ", block request " + std::to_string(k) + " of " +
                 std::to_string(requests) + " fails");
    options.memory.fail_block_request = k;
    auto ctx = TestDevice::get().make_context(options);
    bool failed = false;
    try {
      run(*ctx);
    } catch (const vk::VulkanError& e) {
      failed = true;
      EXPECT_EQ(e.call(), "vkAllocateMemory");
      EXPECT_EQ(e.result(), VK_ERROR_OUT_OF_DEVICE_MEMORY);
      const std::string m = e.what();
      EXPECT_NE(m.find("out of memory"), std::string::npos) << m;
      EXPECT_NE(m.find("fault injected"), std::string::npos) << m;
      EXPECT_NE(m.find(" MiB block for "), std::string::npos)
          << "the error names the size and the buffer: " << m;
    }
    EXPECT_TRUE(failed) << "the injected fault must surface as a VulkanError";
    const vk::MemoryStats s = ctx->memory().stats();
    EXPECT_EQ(s.failed_block_requests, 1u);
    EXPECT_EQ(s.live_allocations, 0u) << "buffers leaked by the failed run";
    EXPECT_EQ(s.used_bytes, 0u) << "bytes leaked by the failed run";
    // The same context runs again (the fault was one request) and gives the clean run's bytes.
    const std::vector<float> again = run(*ctx);
    ASSERT_EQ(again.size(), clean.size());
    EXPECT_EQ(std::memcmp(again.data(), clean.data(), clean.size() * sizeof(float)), 0)
        << "the retry differs from the clean run";
    EXPECT_EQ(ctx->memory().stats().live_allocations, 0u);
    if (failed && !::testing::Test::HasFailure()) ++survived;
  }
  std::cout << "[faults] " << what << ": " << requests << " out-of-memory faults injected, " << survived
            << " failed cleanly, leaked nothing and succeeded on retry\n";
  EXPECT_EQ(survived, requests);
}

TEST_F(FaultInjection, EveryAllocationOfAGemmFailsCleanlyAndRetries) {
  vk::ContextOptions o;
  o.memory.force_staging = true;   // uploads and downloads allocate staging blocks too
  o.memory.block_size = 16 << 10;  // small blocks: each tensor asks for its own, so every one is hit
  sweep_out_of_memory("gemm", o, run_gemm);
}

TEST_F(FaultInjection, EveryAllocationOfATinyFragmentFailsCleanlyAndRetries) {
  vk::ContextOptions o;
  o.memory.block_size = 1 << 20;
  sweep_out_of_memory("tiny fragment", o, run_tiny_fragment);
}

TEST_F(FaultInjection, EveryAllocationOfATrainingStepFailsCleanlyAndRetries) {
  vk::ContextOptions o;
  o.memory.block_size = 8 << 20;  // a few blocks: each of the sweep's runs takes a second
  sweep_out_of_memory("training step", o, run_training_step);
}

TEST_F(FaultInjection, ASubmissionPastTheFenceTimeoutFailsNamingIt) {
  vk::ContextOptions o;
  o.fence_timeout_ms = 1;
  auto ctx = TestDevice::get().make_context(o);
  const int64_t n = 384;
  const Tensor a = Tensor::from(*ctx, {n, n}, random_vector(size_t(n * n), 3), "A");
  const Tensor b = Tensor::from(*ctx, {n, n}, random_vector(size_t(n * n), 4), "B");
  const Tensor c = Tensor::empty(*ctx, {n, n}, DType::f32, "C");
  {
    // 24 dependent-free GEMMs of 384³ (2.7 GFLOP) in one submission: far longer than a millisecond.
    vk::Recorder rec(*ctx);
    for (int i = 0; i < 24; ++i) ops::gemm(rec, a, b, c);
    rec.submit();
    bool timed_out = false;
    try {
      rec.wait();
    } catch (const vk::VulkanError& e) {
      timed_out = true;
      EXPECT_EQ(e.result(), VK_TIMEOUT);
      EXPECT_EQ(e.call(), "vkWaitForFences");
      const std::string m = e.what();
      EXPECT_NE(m.find("waiting for a submission of "), std::string::npos) << m;
      EXPECT_NE(m.find("last 'gemm 384x384x384"), std::string::npos)
          << "the error names the submission's ops: " << m;
      EXPECT_NE(m.find("fence_timeout_ms = 1 ms"), std::string::npos) << m;
    }
    EXPECT_TRUE(timed_out);
    EXPECT_TRUE(ctx->stalled());
    // The work does end here; once it has, the recorder and the context tear down as usual.
    ASSERT_EQ(vkDeviceWaitIdle(TestDevice::get().device()), VK_SUCCESS);
  }
}

}  // namespace
}  // namespace uniplane
