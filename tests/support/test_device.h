// The test harness's Vulkan device. Each test binary creates its own VkInstance (with the Khronos
// validation layer) and VkDevice, and hands them to the engine through the adopt path. Every
// validation message is recorded; VkTest fails any test during which one arrives. The layer's
// synchronisation validation is on (hazards between dispatches, copies, submissions and the host the
// engine's barriers miss); UNIPLANE_TEST_SYNC_VALIDATION=0 turns it off to compare run times.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "engine/vk/context.h"

namespace uniplane::test {

class TestDevice {
 public:
  static TestDevice& get();
  ~TestDevice();

  // The default engine context on the test device (push descriptors on). Every context made here can
  // also run the host's shaders (host/shaders/host_shaders.h).
  vk::Context& ctx() { return *ctx_; }
  // Another engine context on the same adopted device with other options (e.g. no push descriptors).
  std::unique_ptr<vk::Context> make_context(const vk::ContextOptions& options) const;
  vk::ExternalDevice external() const;

  size_t message_count() const;
  std::vector<std::string> messages_since(size_t first) const;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical() const { return physical_; }
  VkDevice device() const { return device_; }
  const vk::ValidationFeatures& validation_features() const { return features_; }

 private:
  TestDevice();
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  vk::ValidationFeatures features_;
  std::vector<std::string> extensions_;
  std::unique_ptr<struct DeviceSetupHolder> setup_;
  std::unique_ptr<vk::Context> ctx_;
  mutable std::mutex mutex_;
  std::vector<std::string> messages_;
  friend VKAPI_ATTR VkBool32 VKAPI_CALL record_message(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                       VkDebugUtilsMessageTypeFlagsEXT,
                                                       const VkDebugUtilsMessengerCallbackDataEXT*, void*);
};

// Base fixture: fails the test if the validation layer said anything while it ran.
class VkTest : public ::testing::Test {
 protected:
  void SetUp() override { first_message_ = TestDevice::get().message_count(); }
  void TearDown() override;
  vk::Context& ctx() { return TestDevice::get().ctx(); }

 private:
  size_t first_message_ = 0;
};

}  // namespace uniplane::test
