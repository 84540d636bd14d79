#include "engine/vk/vk_check.h"

#include <string>

namespace uniplane::vk {

const char* result_name(VkResult result) {
  switch (result) {
#define UP_CASE(x) \
  case x:          \
    return #x;
    UP_CASE(VK_SUCCESS)
    UP_CASE(VK_NOT_READY)
    UP_CASE(VK_TIMEOUT)
    UP_CASE(VK_EVENT_SET)
    UP_CASE(VK_EVENT_RESET)
    UP_CASE(VK_INCOMPLETE)
    UP_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    UP_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    UP_CASE(VK_ERROR_INITIALIZATION_FAILED)
    UP_CASE(VK_ERROR_DEVICE_LOST)
    UP_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    UP_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    UP_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    UP_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    UP_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    UP_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    UP_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    UP_CASE(VK_ERROR_FRAGMENTED_POOL)
    UP_CASE(VK_ERROR_UNKNOWN)
    UP_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    UP_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    UP_CASE(VK_ERROR_FRAGMENTATION)
    UP_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    UP_CASE(VK_PIPELINE_COMPILE_REQUIRED)
#undef UP_CASE
    default:
      return "VkResult(unknown)";
  }
}

namespace {
std::string describe(const char* call, VkResult result, const std::string& context) {
  std::string msg = std::string(call) + (result == VK_TIMEOUT ? " returned " : " failed with ") +
                    result_name(result) + " (" + std::to_string(static_cast<int>(result)) + ")";
  if (result == VK_ERROR_OUT_OF_DEVICE_MEMORY) msg += ": the device is out of memory";
  if (result == VK_ERROR_OUT_OF_HOST_MEMORY) msg += ": the host is out of memory";
  if (result == VK_ERROR_DEVICE_LOST)
    msg += ": the device was lost (driver reset or crash, or a shader that never ends); its work is gone";
  if (result == VK_TIMEOUT)
    msg += ": the work did not finish in time (a stuck device or an overlong submission)";
  if (!context.empty()) msg += " while " + context;
  return msg;
}
}  // namespace

VulkanError::VulkanError(const char* call, VkResult result, std::string context)
    : Error(describe(call, result, context)), call_(call), result_(result), context_(std::move(context)) {}

void check(VkResult result, const char* call, const std::string& context) {
  if (result != VK_SUCCESS) throw VulkanError(call, result, context);
}

}  // namespace uniplane::vk
