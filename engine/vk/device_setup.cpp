#include "engine/vk/device_setup.h"

#include <cstring>

#include "engine/vk/caps.h"
#include "engine/vk/vk_check.h"

namespace uniplane::vk {

DeviceSetup::DeviceSetup(VkPhysicalDevice physical) : physical_(physical) {
  uint32_t n = 0;
  UP_VK(vkEnumerateDeviceExtensionProperties(physical, nullptr, &n, nullptr), "listing device extensions");
  std::vector<VkExtensionProperties> avail(n);
  UP_VK(vkEnumerateDeviceExtensionProperties(physical, nullptr, &n, avail.data()),
        "listing device extensions");
  auto available = [&](const char* name) {
    for (const auto& e : avail)
      if (std::strcmp(e.extensionName, name) == 0) return true;
    return false;
  };
  const DeviceCaps sup = query_supported_caps(physical, 0);

  f2_.pNext = &f11_;
  f11_.pNext = &f12_;
  f11_.storageBuffer16BitAccess = sup.storage_buffer_16bit;
  f12_.shaderFloat16 = sup.float16_arithmetic;
  f12_.timelineSemaphore = sup.timeline_semaphore;
  f12_.hostQueryReset = sup.host_query_reset;
  void** tail = &f12_.pNext;
  if (available(VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME))
    ext_names_.push_back(VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME);
  if (available(VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME) && sup.float32_atomic_add) {
    ext_names_.push_back(VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME);
    fa_.shaderBufferFloat32AtomicAdd = VK_TRUE;
    *tail = &fa_;
    tail = &fa_.pNext;
  }
  if (available(VK_EXT_SUBGROUP_SIZE_CONTROL_EXTENSION_NAME) && sup.subgroup_size_control) {
    ext_names_.push_back(VK_EXT_SUBGROUP_SIZE_CONTROL_EXTENSION_NAME);
    fs_.subgroupSizeControl = VK_TRUE;
    fs_.computeFullSubgroups = VK_TRUE;
    *tail = &fs_;
    tail = &fs_.pNext;
  }
  for (const auto& e : ext_names_) ext_ptrs_.push_back(e.c_str());
}

VkDevice DeviceSetup::create_device(uint32_t queue_family) const {
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qi.queueFamilyIndex = queue_family;
  qi.queueCount = 1;
  qi.pQueuePriorities = &priority;
  VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  di.pNext = &f2_;
  di.queueCreateInfoCount = 1;
  di.pQueueCreateInfos = &qi;
  di.enabledExtensionCount = uint32_t(ext_ptrs_.size());
  di.ppEnabledExtensionNames = ext_ptrs_.data();
  VkDevice device = VK_NULL_HANDLE;
  UP_VK(vkCreateDevice(physical_, &di, nullptr, &device), "creating a Vulkan device");
  return device;
}

}  // namespace uniplane::vk
