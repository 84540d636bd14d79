#include "engine/vk/context.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <iostream>

#include "engine/vk/device_setup.h"
#include "engine/vk/pipeline_cache.h"
#include "engine/vk/profiler.h"
#include "engine/vk/shader_override.h"
#include "engine/vk/vk_check.h"

namespace uniplane::vk {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

int class_rank(DeviceClass c) {
  switch (c) {
    case DeviceClass::discrete_gpu:
      return 0;
    case DeviceClass::integrated_gpu:
      return 1;
    case DeviceClass::virtual_gpu:
      return 2;
    case DeviceClass::cpu:
      return 3;
    default:
      return 4;
  }
}

bool has(const std::vector<std::string>& v, const char* s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// What the application enabled, read from the pNext chain it passed to vkCreateDevice.
struct EnabledFeatures {
  bool storage16 = false, float16 = false, timeline = false, host_query_reset = false, atomic_add = false,
       sg_control = false;
};

EnabledFeatures read_feature_chain(const void* chain) {
  EnabledFeatures e;
  for (auto* s = static_cast<const VkBaseInStructure*>(chain); s; s = s->pNext) {
    switch (s->sType) {
      case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES:
        e.storage16 |= reinterpret_cast<const VkPhysicalDeviceVulkan11Features*>(s)->storageBuffer16BitAccess;
        break;
      case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES: {
        auto* f = reinterpret_cast<const VkPhysicalDeviceVulkan12Features*>(s);
        e.float16 |= f->shaderFloat16;
        e.timeline |= f->timelineSemaphore;
        e.host_query_reset |= f->hostQueryReset;
        break;
      }
      case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_16BIT_STORAGE_FEATURES:
        e.storage16 |=
            reinterpret_cast<const VkPhysicalDevice16BitStorageFeatures*>(s)->storageBuffer16BitAccess;
        break;
      case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_FLOAT16_INT8_FEATURES:
        e.float16 |= reinterpret_cast<const VkPhysicalDeviceShaderFloat16Int8Features*>(s)->shaderFloat16;
        break;
      case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_TIMELINE_SEMAPHORE_FEATURES:
        e.timeline |=
            reinterpret_cast<const VkPhysicalDeviceTimelineSemaphoreFeatures*>(s)->timelineSemaphore;
        break;
      case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_HOST_QUERY_RESET_FEATURES:
        e.host_query_reset |=
            reinterpret_cast<const VkPhysicalDeviceHostQueryResetFeatures*>(s)->hostQueryReset;
        break;
      case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_FEATURES_EXT:
        e.atomic_add |= reinterpret_cast<const VkPhysicalDeviceShaderAtomicFloatFeaturesEXT*>(s)
                            ->shaderBufferFloat32AtomicAdd;
        break;
      case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_SIZE_CONTROL_FEATURES_EXT: {
        auto* f = reinterpret_cast<const VkPhysicalDeviceSubgroupSizeControlFeaturesEXT*>(s);
        e.sg_control |= f->subgroupSizeControl && f->computeFullSubgroups;
        break;
      }
      default:
        break;
    }
  }
  return e;
}

}  // namespace

std::vector<DeviceListing> list_devices(const Instance& instance) {
  std::vector<DeviceListing> out;
  uint32_t index = 0;
  for (VkPhysicalDevice pd : instance.physical_devices()) {
    uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
    std::vector<VkQueueFamilyProperties> fams(n);
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, fams.data());
    int best = -1;
    for (uint32_t f = 0; f < n; ++f) {
      if (!(fams[f].queueFlags & VK_QUEUE_COMPUTE_BIT)) continue;
      // Prefer a family with timestamps; among those the first (usually the universal queue).
      if (best < 0 || (fams[f].timestampValidBits > 0 && fams[best].timestampValidBits == 0)) best = int(f);
    }
    if (best >= 0) out.push_back({index, pd, uint32_t(best), query_supported_caps(pd, uint32_t(best))});
    ++index;
  }
  return out;
}

const DeviceListing& select_device(const std::vector<DeviceListing>& devices, const std::string& selector) {
  if (devices.empty())
    throw Error("no Vulkan device with a compute queue was found (is mesa-vulkan-drivers installed?)");
  auto names = [&] {
    std::string s;
    for (const auto& d : devices) s += "\n  " + std::to_string(d.index) + ": " + d.caps.name;
    return s;
  };
  if (!selector.empty()) {
    const bool numeric =
        std::all_of(selector.begin(), selector.end(), [](char c) { return std::isdigit(c); });
    for (const auto& d : devices) {
      if (numeric ? std::to_string(d.index) == selector
                  : lower(d.caps.name).find(lower(selector)) != std::string::npos)
        return d;
    }
    throw Error("no Vulkan device matches '" + selector + "'; available:" + names());
  }
  const DeviceListing* best = &devices[0];
  for (const auto& d : devices)
    if (class_rank(d.caps.device_class) < class_rank(best->caps.device_class)) best = &d;
  return *best;
}

Context::Context(const ContextOptions& options) : options_(options), owns_device_(true) {
  if (!options.shader_dir.empty())
    check_shader_dir(options.shader_dir, options.shader_registries);  // before any Vulkan object
  InstanceOptions io;
  io.validation = options.validation;
  io.validation_features = options.validation_features;
  io.on_message = options.on_message;
  instance_ = std::make_unique<Instance>(io);
  const auto devices = list_devices(*instance_);
  const DeviceListing& chosen = select_device(devices, options.device);
  physical_ = chosen.physical;
  queue_family_ = chosen.compute_queue_family;

  // Enable every optional feature the engine can use and the device has.
  const DeviceSetup setup(physical_);
  device_ = setup.create_device(queue_family_);
  vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
  try {
    finish_setup(setup.features(), setup.extension_names());
  } catch (...) {
    profiler_.reset();
    pipelines_.reset();
    memory_.reset();
    if (pool_) vkDestroyCommandPool(device_, pool_, nullptr);
    vkDestroyDevice(device_, nullptr);
    throw;
  }
}

Context::Context(const ExternalDevice& ext, const ContextOptions& options) : options_(options) {
  if (!options.shader_dir.empty()) check_shader_dir(options.shader_dir, options.shader_registries);
  if (!ext.physical_device || !ext.device)
    throw Error("adopting a Vulkan device: the VkPhysicalDevice and VkDevice handles must not be null");
  if (options.validation || options.validation_features.any())
    throw Error(
        "adopting a Vulkan device: validation is the application's choice; enable the layer on its "
        "VkInstance instead of ContextOptions::validation");
  instance_ = std::make_unique<Instance>(ext.instance, ext.instance_debug_utils);
  physical_ = ext.physical_device;
  device_ = ext.device;
  queue_family_ = ext.queue_family;
  vkGetDeviceQueue(device_, queue_family_, ext.queue_index, &queue_);
  if (!queue_) throw Error("adopting a Vulkan device: queue family/index has no queue");
  finish_setup(ext.enabled_features, ext.device_extensions);
}

void Context::finish_setup(const void* enabled_chain, const std::vector<std::string>& extensions) {
  caps_ = query_supported_caps(physical_, queue_family_);
  const EnabledFeatures en = read_feature_chain(enabled_chain);
  caps_.storage_buffer_16bit &= en.storage16;
  caps_.float16_arithmetic &= en.float16;
  caps_.timeline_semaphore &= en.timeline;
  caps_.host_query_reset &= en.host_query_reset;
  caps_.float32_atomic_add &= en.atomic_add && has(extensions, VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME);
  caps_.subgroup_size_control &=
      en.sg_control && has(extensions, VK_EXT_SUBGROUP_SIZE_CONTROL_EXTENSION_NAME);
  caps_.push_descriptor &= has(extensions, VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME);

  push_descriptors_ = caps_.push_descriptor && options_.use_push_descriptors;
  if (push_descriptors_) {
    cmd_push_descriptor_set = reinterpret_cast<PFN_vkCmdPushDescriptorSetKHR>(
        vkGetDeviceProcAddr(device_, "vkCmdPushDescriptorSetKHR"));
    push_descriptors_ = cmd_push_descriptor_set != nullptr;
  }
  switch (options_.kernels) {
    case KernelTarget::cpu:
      cpu_kernels_ = true;
      break;
    case KernelTarget::gpu:
      cpu_kernels_ = false;
      break;
    default:
      cpu_kernels_ = caps_.is_cpu();
      break;
  }
  for (int i = 0; i < 3; ++i) {
    wg_limit_[i] = caps_.max_workgroup_count[i];
    if (options_.workgroup_count_limit) wg_limit_[i] = std::min(wg_limit_[i], options_.workgroup_count_limit);
  }
  VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pi.queueFamilyIndex = queue_family_;
  UP_VK(vkCreateCommandPool(device_, &pi, nullptr, &pool_), "creating the engine's command pool");
  memory_ = std::make_unique<MemoryAllocator>(device_, physical_, caps_, options_.memory);
  pipelines_ = std::make_unique<PipelineCache>(*this);
  if (options_.profile) profiler_ = std::make_unique<Profiler>(*this);
}

Context::~Context() {
  // A recorder whose submission never finished left its buffers alive: their memory must stay too.
  if (stalled_ && device_ && (!drain_queue() || (memory_ && memory_->stats().live_allocations > 0))) {
    std::cerr << "uniplane: the device did not finish its work in time; the engine's Vulkan objects are "
                 "left to the driver\n";
    // Freeing memory or pipelines a running submission uses is undefined; the process is ending anyway.
    (void)profiler_.release();
    (void)pipelines_.release();
    (void)memory_.release();
    return;
  }
  if (device_) vkDeviceWaitIdle(device_);
  profiler_.reset();
  pipelines_.reset();
  if (memory_ && memory_->stats().live_allocations > 0)
    std::cerr << "uniplane: " << memory_->stats().live_allocations
              << " buffers still alive when their Context was destroyed (destroy tensors first)\n";
  memory_.reset();
  if (pool_) vkDestroyCommandPool(device_, pool_, nullptr);
  if (owns_device_ && device_) vkDestroyDevice(device_, nullptr);
}

void Context::submit(VkCommandBuffer cmd, VkFence fence, VkSemaphore timeline, uint64_t signal_value) {
  VkTimelineSemaphoreSubmitInfo ti{VK_STRUCTURE_TYPE_TIMELINE_SEMAPHORE_SUBMIT_INFO};
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  if (timeline) {
    ti.signalSemaphoreValueCount = 1;
    ti.pSignalSemaphoreValues = &signal_value;
    si.pNext = &ti;
    si.signalSemaphoreCount = 1;
    si.pSignalSemaphores = &timeline;
  }
  std::lock_guard<std::mutex> lock(queue_mutex_);
  UP_VK(vkQueueSubmit(queue_, 1, &si, fence), "submitting compute work");
}

void Context::record_and_run(void (*fn)(void*, VkCommandBuffer), void* user, const char* what) {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  {
    std::lock_guard<std::mutex> lock(pool_mutex_);
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    UP_VK(vkAllocateCommandBuffers(device_, &ai, &cmd), what);
  }
  VkFence fence = VK_NULL_HANDLE;
  auto cleanup = [&] {
    if (fence) vkDestroyFence(device_, fence, nullptr);
    std::lock_guard<std::mutex> lock(pool_mutex_);
    vkFreeCommandBuffers(device_, pool_, 1, &cmd);
  };
  try {
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    UP_VK(vkBeginCommandBuffer(cmd, &bi), what);
    fn(user, cmd);
    UP_VK(vkEndCommandBuffer(cmd), what);
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    UP_VK(vkCreateFence(device_, &fi, nullptr, &fence), what);
    submit(cmd, fence);
    wait_for_fence(fence, what);
  } catch (...) {
    // After a timed-out wait the device may still use the command buffer, the fence and the caller's
    // buffers, which unwinding frees: a bounded grace period first, else they are left to the driver.
    if (stalled_ && fence && !drain_queue()) throw;
    cleanup();
    throw;
  }
  cleanup();
}

void Context::name_object(VkObjectType type, uint64_t handle, const std::string& name) const {
  if (!instance_->set_object_name || name.empty()) return;
  VkDebugUtilsObjectNameInfoEXT ni{VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
  ni.objectType = type;
  ni.objectHandle = handle;
  ni.pObjectName = name.c_str();
  instance_->set_object_name(device_, &ni);
}

namespace {
uint64_t timeout_ns(uint64_t ms) {
  constexpr uint64_t kMaxMs = UINT64_MAX / 1000000;
  return ms == 0 || ms >= kMaxMs ? UINT64_MAX : ms * 1000000;
}
}  // namespace

void Context::wait_for_fence(VkFence fence, const std::string& what) {
  const VkResult r = vkWaitForFences(device_, 1, &fence, VK_TRUE, timeout_ns(options_.fence_timeout_ms));
  if (r == VK_SUCCESS) return;
  if (r == VK_TIMEOUT || r == VK_ERROR_DEVICE_LOST) stalled_ = true;
  if (r == VK_TIMEOUT)
    throw VulkanError("vkWaitForFences", r,
                      what + " (not finished after ContextOptions::fence_timeout_ms = " +
                          std::to_string(options_.fence_timeout_ms) + " ms)");
  check(r, "vkWaitForFences", what);
}

bool Context::drain_queue() {
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence = VK_NULL_HANDLE;
  if (vkCreateFence(device_, &fi, nullptr, &fence) != VK_SUCCESS) return false;
  VkResult r;
  {
    // A fence signalled by an empty submission waits for every earlier submission on the queue.
    std::lock_guard<std::mutex> lock(queue_mutex_);
    r = vkQueueSubmit(queue_, 0, nullptr, fence);
  }
  // At least a second: a queue that has just caught up must not count as stuck at a tiny test timeout.
  const uint64_t ms =
      options_.fence_timeout_ms == 0 ? 0 : std::max<uint64_t>(options_.fence_timeout_ms, 1000);
  if (r == VK_SUCCESS) r = vkWaitForFences(device_, 1, &fence, VK_TRUE, timeout_ns(ms));
  if (r == VK_TIMEOUT) return false;  // the fence is still pending: left to the driver
  vkDestroyFence(device_, fence, nullptr);
  return r == VK_SUCCESS;
}

void Context::wait_idle() const {
  UP_VK(vkDeviceWaitIdle(device_), "waiting for the device to go idle");
}

}  // namespace uniplane::vk
