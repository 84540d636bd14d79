#include "engine/vk/instance.h"

#include <cstring>
#include <iostream>

#include "engine/vk/vk_check.h"

namespace uniplane::vk {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool instance_extension_available(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceExtensionProperties(nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> exts(n);
  vkEnumerateInstanceExtensionProperties(nullptr, &n, exts.data());
  for (const auto& e : exts)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

VKAPI_ATTR VkBool32 VKAPI_CALL on_debug_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                VkDebugUtilsMessageTypeFlagsEXT,
                                                const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                void* user) {
  auto* cb = static_cast<MessageCallback*>(user);
  MessageSeverity s = MessageSeverity::verbose;
  if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)
    s = MessageSeverity::error;
  else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT)
    s = MessageSeverity::warning;
  else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_INFO_BIT_EXT)
    s = MessageSeverity::info;
  if (cb && *cb) (*cb)(s, data && data->pMessage ? data->pMessage : "");
  return VK_FALSE;
}

}  // namespace

std::vector<VkValidationFeatureEnableEXT> validation_feature_enables(const ValidationFeatures& features) {
  std::vector<VkValidationFeatureEnableEXT> out;
  if (features.synchronization) out.push_back(VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT);
  if (features.gpu_assisted) {
    out.push_back(VK_VALIDATION_FEATURE_ENABLE_GPU_ASSISTED_EXT);
    out.push_back(VK_VALIDATION_FEATURE_ENABLE_GPU_ASSISTED_RESERVE_BINDING_SLOT_EXT);
  }
  return out;
}

bool validation_layer_available() {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (const auto& l : layers)
    if (std::strcmp(l.layerName, kValidationLayer) == 0) return true;
  return false;
}

Instance::Instance(const InstanceOptions& options) : owned_(true), validation_(options.validation) {
  if (options.validation_features.any() && !options.validation)
    throw Error("InstanceOptions::validation_features needs InstanceOptions::validation (the layer)");
  if (options.validation && !validation_layer_available())
    throw Error(std::string("the Vulkan validation layer ") + kValidationLayer +
                " is not installed (Debian: apt-get install vulkan-validationlayers)");
  std::vector<const char*> exts;
  debug_utils_ = instance_extension_available(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  if (debug_utils_) exts.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  const bool portability = instance_extension_available(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
  if (portability) exts.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);

  // VkValidationFeaturesEXT belongs to VK_EXT_validation_features, which the layer itself provides.
  if (options.validation && options.validation_features.any())
    exts.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "uniplane";
  app.pEngineName = "UniPlane-VK";
  app.apiVersion = VK_API_VERSION_1_2;

  callback_ = std::make_unique<MessageCallback>(options.on_message);
  if (!*callback_) {
    *callback_ = [](MessageSeverity s, std::string_view m) {
      if (s == MessageSeverity::warning || s == MessageSeverity::error)
        std::cerr << "[vulkan " << (s == MessageSeverity::error ? "error" : "warning") << "] " << m << "\n";
    };
  }
  VkDebugUtilsMessengerCreateInfoEXT mci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  mci.messageSeverity =
      VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  mci.pfnUserCallback = on_debug_message;
  mci.pUserData = callback_.get();

  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pApplicationInfo = &app;
  ci.enabledExtensionCount = static_cast<uint32_t>(exts.size());
  ci.ppEnabledExtensionNames = exts.data();
  if (portability) ci.flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
  if (options.validation) {
    ci.enabledLayerCount = 1;
    ci.ppEnabledLayerNames = &kValidationLayer;
  }
  if (debug_utils_ && options.validation) ci.pNext = &mci;  // also catches messages of vkCreateInstance
  const std::vector<VkValidationFeatureEnableEXT> enables =
      validation_feature_enables(options.validation_features);
  VkValidationFeaturesEXT vf{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  if (options.validation && !enables.empty()) {
    vf.enabledValidationFeatureCount = uint32_t(enables.size());
    vf.pEnabledValidationFeatures = enables.data();
    vf.pNext = ci.pNext;
    ci.pNext = &vf;
  }
  UP_VK(vkCreateInstance(&ci, nullptr, &instance_), "creating the Vulkan instance");
  if (debug_utils_) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (create) {
      VkResult r = create(instance_, &mci, nullptr, &messenger_);
      if (r != VK_SUCCESS) {
        vkDestroyInstance(instance_, nullptr);
        check(r, "vkCreateDebugUtilsMessengerEXT", "routing validation messages");
      }
    }
    load_debug_utils();
  }
}

Instance::Instance(VkInstance borrowed, bool debug_utils)
    : instance_(borrowed), owned_(false), debug_utils_(debug_utils) {
  if (borrowed == VK_NULL_HANDLE) throw Error("adopting a Vulkan instance: the VkInstance handle is null");
  if (debug_utils_) load_debug_utils();
}

void Instance::load_debug_utils() {
  cmd_begin_label = reinterpret_cast<PFN_vkCmdBeginDebugUtilsLabelEXT>(
      vkGetInstanceProcAddr(instance_, "vkCmdBeginDebugUtilsLabelEXT"));
  cmd_end_label = reinterpret_cast<PFN_vkCmdEndDebugUtilsLabelEXT>(
      vkGetInstanceProcAddr(instance_, "vkCmdEndDebugUtilsLabelEXT"));
  set_object_name = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(
      vkGetInstanceProcAddr(instance_, "vkSetDebugUtilsObjectNameEXT"));
  if (!cmd_begin_label || !cmd_end_label) {
    cmd_begin_label = nullptr;
    cmd_end_label = nullptr;
    debug_utils_ = false;
  }
}

Instance::~Instance() {
  if (!owned_) return;
  if (messenger_ != VK_NULL_HANDLE) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
  }
  vkDestroyInstance(instance_, nullptr);
}

std::vector<VkPhysicalDevice> Instance::physical_devices() const {
  uint32_t n = 0;
  UP_VK(vkEnumeratePhysicalDevices(instance_, &n, nullptr), "listing physical devices");
  std::vector<VkPhysicalDevice> out(n);
  UP_VK(vkEnumeratePhysicalDevices(instance_, &n, out.data()), "listing physical devices");
  out.resize(n);
  return out;
}

}  // namespace uniplane::vk
