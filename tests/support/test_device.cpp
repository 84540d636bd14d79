#include "tests/support/test_device.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "engine/vk/device_setup.h"
#include "engine/vk/vk_check.h"
#include "host/shaders/host_shaders.h"

namespace uniplane::test {

struct DeviceSetupHolder {
  explicit DeviceSetupHolder(VkPhysicalDevice p) : setup(p) {}
  vk::DeviceSetup setup;
};

VKAPI_ATTR VkBool32 VKAPI_CALL record_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                              VkDebugUtilsMessageTypeFlagsEXT,
                                              const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  if (!(severity &
        (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)))
    return VK_FALSE;
  auto* dev = static_cast<TestDevice*>(user);
  const std::string msg = data && data->pMessage ? data->pMessage : "(no text)";
  std::cerr << "[validation] " << msg << "\n";
  std::lock_guard<std::mutex> lock(dev->mutex_);
  dev->messages_.push_back(msg);
  return VK_FALSE;
}

namespace {
vk::ValidationFeatures test_validation_features() {
  vk::ValidationFeatures f;
  const char* env = std::getenv("UNIPLANE_TEST_SYNC_VALIDATION");
  f.synchronization = !(env && std::strcmp(env, "0") == 0);
  return f;
}
}  // namespace

TestDevice& TestDevice::get() {
  // tools/sanitize.sh runs the host tests with LeakSanitizer and UNIPLANE_TEST_NO_DEVICE=1: a test there
  // that reaches for the device would load lavapipe (whose leaks and JIT LeakSanitizer cannot handle), so
  // it stops at once, naming itself, to be moved to the device set.
  if (const char* env = std::getenv("UNIPLANE_TEST_NO_DEVICE"); env && std::strcmp(env, "1") == 0) {
    const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
    std::fprintf(stderr,
                 "%s.%s uses the test device, but UNIPLANE_TEST_NO_DEVICE=1 (tools/sanitize.sh's host set)\n",
                 test ? test->test_suite_name() : "?", test ? test->name() : "?");
    std::abort();
  }
  static TestDevice device;
  return device;
}

TestDevice::TestDevice() {
  if (!vk::validation_layer_available())
    throw Error("tests need the Khronos validation layer (apt-get install vulkan-validationlayers)");
  const char* layer = "VK_LAYER_KHRONOS_validation";
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "uniplane-tests";
  app.apiVersion = VK_API_VERSION_1_2;
  VkDebugUtilsMessengerCreateInfoEXT mci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  mci.messageSeverity =
      VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mci.messageType =
      VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT;
  mci.pfnUserCallback = record_message;
  mci.pUserData = this;
  features_ = test_validation_features();
  const std::vector<VkValidationFeatureEnableEXT> enables = vk::validation_feature_enables(features_);
  VkValidationFeaturesEXT vf{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  vf.pNext = &mci;
  vf.enabledValidationFeatureCount = uint32_t(enables.size());
  vf.pEnabledValidationFeatures = enables.data();
  std::vector<const char*> exts = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
  if (!enables.empty()) exts.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pNext = enables.empty() ? static_cast<const void*>(&mci) : &vf;
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = 1;
  ci.ppEnabledLayerNames = &layer;
  ci.enabledExtensionCount = uint32_t(exts.size());
  ci.ppEnabledExtensionNames = exts.data();
  UP_VK(vkCreateInstance(&ci, nullptr, &instance_), "creating the test instance");
  auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
      vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
  UP_VK(create(instance_, &mci, nullptr, &messenger_), "creating the test debug messenger");

  vk::Instance borrowed(instance_, true);
  const auto devices = vk::list_devices(borrowed);
  const auto& chosen = vk::select_device(devices, "");
  physical_ = chosen.physical;
  queue_family_ = chosen.compute_queue_family;
  setup_ = std::make_unique<DeviceSetupHolder>(physical_);
  device_ = setup_->setup.create_device(queue_family_);
  extensions_ = setup_->setup.extension_names();
  ctx_ = std::make_unique<vk::Context>(external(), host::with_host_shaders({}));
  std::cerr << "[test device] " << ctx_->caps().name << " ("
            << vk::device_class_name(ctx_->caps().device_class) << "), push descriptors "
            << (ctx_->push_descriptors() ? "on" : "off") << ", synchronization validation "
            << (features_.synchronization ? "on" : "off") << "\n";
}

TestDevice::~TestDevice() {
  ctx_.reset();
  if (device_) vkDestroyDevice(device_, nullptr);
  auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
      vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
  if (destroy && messenger_) destroy(instance_, messenger_, nullptr);
  if (instance_) vkDestroyInstance(instance_, nullptr);
}

vk::ExternalDevice TestDevice::external() const {
  vk::ExternalDevice e;
  e.instance = instance_;
  e.physical_device = physical_;
  e.device = device_;
  e.queue_family = queue_family_;
  e.queue_index = 0;
  e.instance_debug_utils = true;
  e.device_extensions = extensions_;
  e.enabled_features = setup_->setup.features();
  return e;
}

std::unique_ptr<vk::Context> TestDevice::make_context(const vk::ContextOptions& options) const {
  return std::make_unique<vk::Context>(external(), host::with_host_shaders(options));
}

size_t TestDevice::message_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return messages_.size();
}

std::vector<std::string> TestDevice::messages_since(size_t first) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::vector<std::string>(messages_.begin() + std::min(first, messages_.size()), messages_.end());
}

void VkTest::TearDown() {
  const auto msgs = TestDevice::get().messages_since(first_message_);
  EXPECT_TRUE(msgs.empty()) << msgs.size() << " validation message(s); first: " << msgs.front();
}

}  // namespace uniplane::test
