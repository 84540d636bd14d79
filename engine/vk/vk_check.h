// Checked Vulkan calls. Every failed Vulkan call becomes a VulkanError that names the call, the VkResult
// and what the engine was doing; everything else the engine refuses is an Error (engine/util/error.h).
#pragma once

#include <vulkan/vulkan.h>

#include <string>

#include "engine/util/error.h"

namespace uniplane::vk {

// "VK_ERROR_OUT_OF_DEVICE_MEMORY" etc.; unknown codes print as their number.
const char* result_name(VkResult result);

class VulkanError : public Error {
 public:
  VulkanError(const char* call, VkResult result, std::string context);

  const std::string& call() const { return call_; }
  VkResult result() const { return result_; }
  const std::string& context() const { return context_; }
  bool out_of_device_memory() const { return result_ == VK_ERROR_OUT_OF_DEVICE_MEMORY; }

 private:
  std::string call_;
  VkResult result_;
  std::string context_;
};

// Throws VulkanError unless result is VK_SUCCESS (or one of the non-error codes the caller accepts).
void check(VkResult result, const char* call, const std::string& context);

}  // namespace uniplane::vk

// UP_VK(vkCreateBuffer(...), "tensor 'x' (4 MiB)") checks the result and names the call in the error.
#define UP_VK(expr, context) ::uniplane::vk::check((expr), #expr, (context))
