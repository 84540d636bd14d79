// VkInstance, owned or borrowed, with the debug-utils messenger that routes validation messages to a
// callback. A borrowed instance is never destroyed.
#pragma once

#include <vulkan/vulkan.h>

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace uniplane::vk {

enum class MessageSeverity { verbose, info, warning, error };
using MessageCallback = std::function<void(MessageSeverity, std::string_view message)>;

// The validation layer's optional checks (VkValidationFeaturesEXT), beside its default core checks.
struct ValidationFeatures {
  // Read/write hazards between commands, submissions and the host that barriers do not order.
  bool synchronization = false;
  // Instrumented shaders: out-of-bounds descriptor accesses (slow: every shader is rewritten).
  bool gpu_assisted = false;
  bool any() const { return synchronization || gpu_assisted; }
};

// The VkValidationFeatureEnableEXT values `features` asks for (empty when none).
std::vector<VkValidationFeatureEnableEXT> validation_feature_enables(const ValidationFeatures& features);

struct InstanceOptions {
  bool validation = false;  // enable VK_LAYER_KHRONOS_validation (fails if the layer is missing)
  ValidationFeatures validation_features;  // only with `validation`
  MessageCallback on_message;  // validation / debug messages; default prints warnings+errors to stderr
};

class Instance {
 public:
  explicit Instance(const InstanceOptions& options);
  // Borrow an application's instance. `debug_utils` says whether it enabled VK_EXT_debug_utils.
  Instance(VkInstance borrowed, bool debug_utils);
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  VkInstance handle() const { return instance_; }
  bool owned() const { return owned_; }
  bool debug_utils() const { return debug_utils_; }
  bool validation() const { return validation_; }
  std::vector<VkPhysicalDevice> physical_devices() const;

  // VK_EXT_debug_utils entry points (null when the extension is off).
  PFN_vkCmdBeginDebugUtilsLabelEXT cmd_begin_label = nullptr;
  PFN_vkCmdEndDebugUtilsLabelEXT cmd_end_label = nullptr;
  PFN_vkSetDebugUtilsObjectNameEXT set_object_name = nullptr;

 private:
  void load_debug_utils();

  VkInstance instance_ = VK_NULL_HANDLE;
  bool owned_ = false;
  bool debug_utils_ = false;
  bool validation_ = false;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  std::unique_ptr<MessageCallback> callback_;  // stable address for the messenger's user data
};

// Whether the Khronos validation layer is installed.
bool validation_layer_available();

}  // namespace uniplane::vk
