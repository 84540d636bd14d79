// The base error type of the engine, free of Vulkan so that code which only reads files or checks
// arguments (host scene and PLY readers, tools) can throw and catch it without the Vulkan headers.
// Failed Vulkan calls throw vk::VulkanError (engine/vk/vk_check.h), derived from this.
#pragma once

#include <stdexcept>

namespace uniplane {

// Base of every exception the engine throws on purpose (bad arguments, limits, unsupported features).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace uniplane
