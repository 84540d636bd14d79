// Context: adopting an application's device (and never destroying it), capabilities, device selection,
// and error reporting.
#include <gtest/gtest.h>

#include "engine/ops/basic.h"
#include "engine/tensor.h"
#include "engine/vk/vk_check.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::TestDevice;
using test::VkTest;

class ContextTest : public VkTest {};

TEST_F(ContextTest, AdoptedDeviceSurvivesTheEngine) {
  {
    auto engine = TestDevice::get().make_context({});
    EXPECT_FALSE(engine->owns_device());
    EXPECT_EQ(engine->device(), TestDevice::get().device());
    Tensor t = Tensor::empty(*engine, {33}, DType::f32, "t");
    vk::Recorder rec(*engine);
    ops::fill(rec, t, 1.0f);
    rec.submit_and_wait();
  }
  // The device is still alive and usable after the engine context is gone.
  VkQueue q = VK_NULL_HANDLE;
  vkGetDeviceQueue(TestDevice::get().device(), ctx().queue_family(), 0, &q);
  EXPECT_EQ(vkQueueWaitIdle(q), VK_SUCCESS);
  Tensor t = Tensor::empty(ctx(), {5}, DType::f32, "after");
  vk::Recorder rec(ctx());
  ops::fill(rec, t, 3.0f);
  rec.submit_and_wait();
  EXPECT_EQ(t.download<float>()[4], 3.0f);
}

TEST_F(ContextTest, CapabilitiesAreQueried) {
  const vk::DeviceCaps& c = ctx().caps();
  EXPECT_FALSE(c.name.empty());
  EXPECT_GT(c.subgroup_size, 0u);
  EXPECT_TRUE(c.subgroup_basic);
  EXPECT_GE(c.max_storage_buffer_range, 1u << 27);
  EXPECT_GT(c.max_workgroup_invocations, 0u);
  EXPECT_GT(c.max_push_constants, 0u);
  EXPECT_GT(c.timestamp_period_ns, 0.0);
  if (c.is_lavapipe()) {
    EXPECT_TRUE(c.is_cpu());
    EXPECT_TRUE(ctx().cpu_kernels());
  }
}

TEST_F(ContextTest, AdoptPathOnlyUsesWhatTheAppEnabled) {
  vk::ExternalDevice ext = TestDevice::get().external();
  ext.device_extensions.clear();  // pretend the app enabled no extensions
  ext.enabled_features = nullptr;
  vk::Context engine(ext, {});
  EXPECT_FALSE(engine.caps().push_descriptor);
  EXPECT_FALSE(engine.push_descriptors());
  EXPECT_FALSE(engine.caps().float32_atomic_add);
  EXPECT_FALSE(engine.caps().timeline_semaphore);
}

TEST_F(ContextTest, DeviceSelection) {
  vk::Instance borrowed(TestDevice::get().instance(), true);
  const auto devices = vk::list_devices(borrowed);
  ASSERT_FALSE(devices.empty());
  EXPECT_EQ(&vk::select_device(devices, "0"), &devices[0]);
  const std::string name = devices[0].caps.name.substr(0, 4);
  EXPECT_NO_THROW(vk::select_device(devices, name));
  try {
    vk::select_device(devices, "no-such-device-xyz");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-device-xyz"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(devices[0].caps.name), std::string::npos) << "lists what exists";
  }
}

TEST(VulkanErrors, NameTheCallTheResultAndTheContext) {
  try {
    vk::check(VK_ERROR_OUT_OF_DEVICE_MEMORY, "vkAllocateMemory(...)", "allocating tensor 'x'");
    FAIL();
  } catch (const vk::VulkanError& e) {
    const std::string m = e.what();
    EXPECT_TRUE(e.out_of_device_memory());
    EXPECT_EQ(e.result(), VK_ERROR_OUT_OF_DEVICE_MEMORY);
    EXPECT_NE(m.find("vkAllocateMemory"), std::string::npos);
    EXPECT_NE(m.find("VK_ERROR_OUT_OF_DEVICE_MEMORY"), std::string::npos);
    EXPECT_NE(m.find("out of memory"), std::string::npos);
    EXPECT_NE(m.find("tensor 'x'"), std::string::npos);
  }
  EXPECT_NO_THROW(vk::check(VK_SUCCESS, "vkFoo", ""));
  EXPECT_STREQ(vk::result_name(VK_ERROR_DEVICE_LOST), "VK_ERROR_DEVICE_LOST");
}

TEST(OwnedContext, CreatesAndDestroysItsOwnDevice) {
  vk::ContextOptions o;
  o.validation = true;
  size_t messages = 0;
  o.on_message = [&](vk::MessageSeverity s, std::string_view m) {
    if (s == vk::MessageSeverity::warning || s == vk::MessageSeverity::error) {
      ++messages;
      ADD_FAILURE() << "validation: " << m;
    }
  };
  {
    vk::Context own(o);
    EXPECT_TRUE(own.owns_device());
    Tensor t = Tensor::empty(own, {100}, DType::f32, "t");
    vk::Recorder rec(own);
    ops::fill(rec, t, 7.0f);
    rec.submit_and_wait();
    EXPECT_EQ(t.download<float>()[99], 7.0f);
  }
  EXPECT_EQ(messages, 0u);
}

}  // namespace
}  // namespace uniplane
