// Memory: tensors are suballocated from shared blocks; released dedicated blocks are cached and reused
// (within the slack, under the byte cap, trimmed on request); the mapped (CPU/UMA) and the staging path
// both round-trip data; oversize buffers are refused with a clear error; out of memory (forced by a
// budget) drops the cache and retries, else names the call, the result and the size.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "engine/ops/basic.h"
#include "engine/tensor.h"
#include "engine/vk/context.h"
#include "engine/vk/vk_check.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::TestDevice;
using test::VkTest;

class MemoryTest : public VkTest {};

std::vector<float> random_vector(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

TEST_F(MemoryTest, ManyTensorsShareFewBlocks) {
  auto engine = TestDevice::get().make_context({});
  std::vector<Tensor> ts;
  for (int i = 0; i < 200; ++i) ts.push_back(Tensor::empty(*engine, {int64_t(97 + i)}, DType::f32, "t"));
  const auto s = engine->memory().stats();
  EXPECT_EQ(s.live_allocations, 200u);
  EXPECT_EQ(s.blocks, 1u) << "200 small tensors should live in one 64 MiB block";
  ts.clear();
  EXPECT_EQ(engine->memory().stats().live_allocations, 0u);
  EXPECT_EQ(engine->memory().stats().used_bytes, 0u);
}

TEST_F(MemoryTest, FreedRangesAreReusedAndCoalesced) {
  vk::ContextOptions o;
  o.memory.block_size = 1 << 20;  // 1 MiB blocks make the reuse visible
  auto engine = TestDevice::get().make_context(o);
  {
    Tensor a = Tensor::empty(*engine, {40000}, DType::f32, "a");  // 160 KB
    Tensor b = Tensor::empty(*engine, {40000}, DType::f32, "b");
    Tensor c = Tensor::empty(*engine, {40000}, DType::f32, "c");
  }
  // With a, b, c freed and coalesced, one 480 KB tensor fits the same block.
  Tensor big = Tensor::empty(*engine, {120000}, DType::f32, "big");
  EXPECT_EQ(engine->memory().stats().blocks, 1u);
  // A tensor over half the block size gets a dedicated block; released, it stays cached until trimmed.
  {
    Tensor huge = Tensor::empty(*engine, {200000}, DType::f32, "huge");
    EXPECT_EQ(engine->memory().stats().blocks, 2u);
  }
  EXPECT_EQ(engine->memory().stats().blocks, 2u);
  EXPECT_EQ(engine->memory().stats().cached_blocks, 1u);
  engine->memory().trim_cache();
  EXPECT_EQ(engine->memory().stats().blocks, 1u);
  EXPECT_EQ(engine->memory().stats().cached_bytes, 0u);
}

VkDeviceMemory memory_of(const Tensor& t) {
  return t.buffer()->allocation().memory;
}

TEST_F(MemoryTest, ReleasedDedicatedBlocksAreReusedWithinTheSlack) {
  vk::ContextOptions o;
  o.memory.block_size = 1 << 20;  // dedicated above 512 KiB
  auto engine = TestDevice::get().make_context(o);
  auto& mem = engine->memory();
  VkDeviceMemory first = VK_NULL_HANDLE;
  for (int step = 0; step < 5; ++step) {
    Tensor t = Tensor::empty(*engine, {200000}, DType::f32, "per_step");  // 800 KB, dedicated
    if (step == 0) first = memory_of(t);
    EXPECT_EQ(memory_of(t), first) << "step " << step << " got a fresh block";
  }
  EXPECT_EQ(mem.stats().dedicated_allocations, 1u);
  EXPECT_EQ(mem.stats().dedicated_reuses, 4u);
  {
    // Smaller by under the 25% slack: reused. Much smaller (> 25% waste) or larger: a fresh block.
    Tensor a = Tensor::empty(*engine, {170000}, DType::f32, "a");
    EXPECT_EQ(memory_of(a), first);
    Tensor b = Tensor::empty(*engine, {200000}, DType::f32, "b");  // `first` is taken: fresh
    EXPECT_NE(memory_of(b), first);
  }
  EXPECT_EQ(mem.stats().dedicated_allocations, 2u);
  EXPECT_EQ(mem.stats().cached_blocks, 2u);
  const uint64_t reuses = mem.stats().dedicated_reuses;
  {
    Tensor small = Tensor::empty(*engine, {140000}, DType::f32, "small");  // 560 KB: 800 KB wastes > 25%
    Tensor large = Tensor::empty(*engine, {210000}, DType::f32, "large");  // 840 KB: does not fit
    EXPECT_NE(memory_of(small), first);
    EXPECT_NE(memory_of(large), first);
  }
  EXPECT_EQ(mem.stats().dedicated_reuses, reuses);
  EXPECT_EQ(mem.stats().live_allocations, 0u);
  EXPECT_EQ(mem.stats().used_bytes, 0u);
}

TEST_F(MemoryTest, TheCacheKeepsToItsByteCapOldestFirst) {
  vk::ContextOptions o;
  o.memory.block_size = 1 << 20;
  o.memory.dedicated_cache_bytes = 2 << 20;  // room for two 800 KB blocks, not three
  auto engine = TestDevice::get().make_context(o);
  auto& mem = engine->memory();
  VkDeviceMemory newest = VK_NULL_HANDLE;
  {
    std::vector<Tensor> ts;
    for (int i = 0; i < 3; ++i) ts.push_back(Tensor::empty(*engine, {200000}, DType::f32, "t"));
    newest = memory_of(ts[2]);
    // Released in order 0, 1, 2: block 0 is the oldest in the cache and goes when block 2 arrives.
    for (auto& t : ts) t = Tensor();
  }
  const auto s = mem.stats();
  EXPECT_EQ(s.cached_blocks, 2u);
  EXPECT_LE(s.cached_bytes, o.memory.dedicated_cache_bytes);
  EXPECT_EQ(s.cache_evictions, 1u);
  EXPECT_EQ(s.blocks, 2u);
  Tensor t = Tensor::empty(*engine, {200000}, DType::f32, "again");
  EXPECT_EQ(mem.stats().dedicated_reuses, 1u);
  Tensor t2 = Tensor::empty(*engine, {200000}, DType::f32, "again2");
  EXPECT_EQ(mem.stats().dedicated_reuses, 2u);
  EXPECT_TRUE(memory_of(t) == newest || memory_of(t2) == newest);
  // A block bigger than the whole cap is freed at once.
  vk::ContextOptions none = o;
  none.memory.dedicated_cache_bytes = 0;
  auto uncached = TestDevice::get().make_context(none);
  { Tensor u = Tensor::empty(*uncached, {200000}, DType::f32, "u"); }
  EXPECT_EQ(uncached->memory().stats().blocks, 0u);
  EXPECT_EQ(uncached->memory().stats().cached_blocks, 0u);
}

// Reused memory is not zero: it holds what the last tensor wrote. Ops that need zeros fill them.
TEST_F(MemoryTest, ReusedMemoryKeepsOldContentsSoZerosAreFilled) {
  vk::ContextOptions o;
  o.memory.block_size = 1 << 20;
  auto engine = TestDevice::get().make_context(o);
  const int64_t n = 200001;  // odd, dedicated
  VkDeviceMemory first = VK_NULL_HANDLE;
  {
    Tensor t = Tensor::from(*engine, {n}, std::vector<float>(size_t(n), 7.5f), "old");
    first = memory_of(t);
  }
  Tensor t = Tensor::empty(*engine, {n}, DType::f32, "new");
  ASSERT_EQ(memory_of(t), first);
  const auto stale = t.download<float>();
  EXPECT_EQ(stale[0], 7.5f) << "the reused block was cleared: this test no longer shows stale contents";
  vk::Recorder rec(*engine);
  ops::fill(rec, t, 0.0f);
  rec.submit_and_wait();
  const auto zeros = t.download<float>();
  EXPECT_EQ(std::count(zeros.begin(), zeros.end(), 0.0f), n);
}

void round_trip(vk::Context& engine) {
  const auto x = random_vector(12345, 11);
  Tensor t = Tensor::from(engine, {12345}, x, "x");
  Tensor y = Tensor::empty(engine, {12345}, DType::f32, "y");
  vk::Recorder rec(engine);
  ops::copy(rec, t, y);
  rec.submit_and_wait();
  EXPECT_EQ(y.download<float>(), x);
}

TEST_F(MemoryTest, MappedPathRoundTrips) {
  auto engine = TestDevice::get().make_context({});
  if (!engine->memory().device_memory_mapped()) GTEST_SKIP() << "device memory is not host-visible here";
  Tensor t = Tensor::empty(*engine, {4}, DType::f32, "m");
  EXPECT_NE(t.buffer()->mapped(), nullptr);
  round_trip(*engine);
}

TEST_F(MemoryTest, StagingPathRoundTrips) {
  vk::ContextOptions o;
  o.memory.force_staging = true;
  auto engine = TestDevice::get().make_context(o);
  EXPECT_FALSE(engine->memory().device_memory_mapped());
  Tensor t = Tensor::empty(*engine, {4}, DType::f32, "s");
  EXPECT_EQ(t.buffer()->mapped(), nullptr) << "forced staging: tensors must not be mapped";
  round_trip(*engine);
}

// Out of device memory, forced by MemoryOptions::budget_bytes: the allocator first frees its cached
// dedicated blocks and retries (which succeeds here), and where that cannot help the error names the
// call, the VkResult, the size and the tensor; the allocator keeps working afterwards.
TEST_F(MemoryTest, OutOfMemoryFreesTheCacheRetriesAndIsReported) {
  vk::ContextOptions o;
  o.memory.block_size = 1 << 20;  // tensors over 512 KiB get dedicated blocks
  o.memory.budget_bytes = 6 << 20;
  auto engine = TestDevice::get().make_context(o);
  auto& mem = engine->memory();
  constexpr int64_t kMiB = (1 << 20) / 4;  // floats per MiB
  { Tensor cached = Tensor::empty(*engine, {3 * kMiB}, DType::f32, "cached"); }
  ASSERT_EQ(mem.stats().cached_bytes, uint64_t(3 << 20));
  // 3 MiB cached + 5 MiB fresh pass the 6 MiB budget: the cache goes, the retry succeeds.
  Tensor big = Tensor::empty(*engine, {5 * kMiB}, DType::f32, "big");
  const vk::MemoryStats s = mem.stats();
  EXPECT_EQ(s.cached_bytes, 0u);
  EXPECT_EQ(s.cache_evictions, 1u);
  EXPECT_EQ(s.reserved_bytes, uint64_t(5 << 20));
  // 5 MiB live + 2 MiB: nothing to free, so the allocation fails, reported as out of device memory.
  try {
    Tensor more = Tensor::empty(*engine, {2 * kMiB}, DType::f32, "more");
    FAIL() << "expected an out-of-memory error";
  } catch (const vk::VulkanError& e) {
    const std::string m = e.what();
    EXPECT_TRUE(e.out_of_device_memory()) << m;
    EXPECT_NE(m.find("vkAllocateMemory"), std::string::npos) << m;
    EXPECT_NE(m.find("VK_ERROR_OUT_OF_DEVICE_MEMORY"), std::string::npos) << m;
    EXPECT_NE(m.find("2.0 MiB"), std::string::npos) << m;
    EXPECT_NE(m.find("'more'"), std::string::npos) << m;
    EXPECT_NE(m.find("budget"), std::string::npos) << m;
  }
  EXPECT_EQ(mem.stats().live_allocations, 1u) << "the failed tensor left nothing behind";
  // Released, the big tensor's block is cached; the next allocation drops it again and data round-trips.
  big = Tensor();
  ASSERT_EQ(mem.stats().cached_bytes, uint64_t(5 << 20));
  const auto v = random_vector(size_t(2 * kMiB), 8);
  Tensor after = Tensor::from(*engine, {2 * kMiB}, v, "after");
  EXPECT_EQ(after.download<float>(), v);
  EXPECT_EQ(mem.stats().cache_evictions, 2u);
}

TEST_F(MemoryTest, OversizeBufferIsRefused) {
  const uint64_t range = ctx().caps().max_storage_buffer_range;
  const int64_t too_many = int64_t(range / 4 + 1024);
  try {
    Tensor t = Tensor::empty(ctx(), {too_many}, DType::f32, "too_big");
    FAIL() << "expected the buffer to be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("maxStorageBufferRange"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("too_big"), std::string::npos) << e.what();
  }
}

TEST_F(MemoryTest, HostDataOfTheWrongTypeOrSizeIsRefused) {
  Tensor t = Tensor::empty(ctx(), {3, 4}, DType::f32, "w");
  EXPECT_THROW(t.upload(std::vector<float>(11)), Error);
  EXPECT_THROW(t.upload(std::vector<int32_t>(12)), Error);
  EXPECT_THROW(t.download<uint32_t>(), Error);
  EXPECT_THROW(t.reshape({5, 3}), Error);
  EXPECT_THROW(t.slice(2, 4), Error);
}

}  // namespace
}  // namespace uniplane
