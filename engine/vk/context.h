// The engine's handle on one Vulkan device and compute queue. Either creates its own instance and
// device, or adopts an application's (and then never destroys them). Owns the memory allocator, the
// pipeline cache and, when profiling, the profiler.
#pragma once

#include <vulkan/vulkan.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "engine/vk/caps.h"
#include "engine/vk/instance.h"
#include "engine/vk/memory.h"
#include "engine/vk/shader_registry.h"

namespace uniplane::vk {

class PipelineCache;
class Profiler;

// Which shader formulations ops pick: register/subgroup kernels without shared memory for CPU devices
// (lavapipe), shared-memory tiled kernels for GPUs. `automatic` decides from the device class.
enum class KernelTarget { automatic, cpu, gpu };

struct ContextOptions {
  std::string device;       // index ("1") or case-insensitive name substring; empty: best device
  bool validation = false;  // Khronos validation layer (owned instance only)
  ValidationFeatures validation_features;  // the layer's optional checks (with `validation` only)
  MessageCallback on_message;              // validation/debug messages (owned instance only)
  std::string pipeline_cache_dir;          // where VkPipelineCache data is kept; empty: memory only
  bool use_push_descriptors = true;        // false forces the descriptor-pool fallback
  bool profile = false;                    // per-dispatch GPU timestamps (see Profiler)
  uint32_t workgroup_count_limit = 0;      // 0: the device limit; smaller values exercise dispatch splitting
  KernelTarget kernels = KernelTarget::automatic;
  MemoryOptions memory;
  // Longest wait for one submission's fence, in milliseconds (0: forever). Past it the wait fails
  // with an Error naming the submission instead of hanging on a stuck device.
  uint64_t fence_timeout_ms = 10 * 60 * 1000;
  // Edited GLSL compiled at run time in place of the embedded SPIR-V: DIR/<name>.comp replaces shader
  // <name> (engine/vk/shader_override.h). Empty: every shader embedded.
  std::string shader_dir;
  // Embedded shaders beyond the engine's that this context's pipelines may use, searched after the
  // engine's (and known to the shader_dir check): a library's own, e.g. the host's
  // (host/shaders/host_shaders.h). Not owned; each must outlive the context.
  ShaderRegistries shader_registries;
};

// An application's device for the engine to use. Fill in what *was enabled* when the app created the
// device: the engine cannot query that and only uses features listed here.
struct ExternalDevice {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  uint32_t queue_family = 0;
  uint32_t queue_index = 0;
  bool instance_debug_utils = false;           // the instance enabled VK_EXT_debug_utils
  std::vector<std::string> device_extensions;  // enabled device extensions
  const void* enabled_features = nullptr;      // the VkPhysicalDeviceFeatures2 chain given to vkCreateDevice
};

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  Context(const ExternalDevice& external, const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const DeviceCaps& caps() const { return caps_; }
  const ContextOptions& options() const { return options_; }
  VkInstance instance() const { return instance_->handle(); }
  const Instance& instance_info() const { return *instance_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return queue_family_; }
  bool owns_device() const { return owns_device_; }

  MemoryAllocator& memory() { return *memory_; }
  PipelineCache& pipelines() { return *pipelines_; }
  Profiler* profiler() { return profiler_.get(); }  // null unless options.profile
  bool push_descriptors() const { return push_descriptors_; }
  bool cpu_kernels() const { return cpu_kernels_; }
  std::array<uint32_t, 3> workgroup_count_limit() const { return wg_limit_; }
  PFN_vkCmdPushDescriptorSetKHR cmd_push_descriptor_set = nullptr;

  // Submits one command buffer on the engine's queue (serialised with a mutex), signalling `fence` and,
  // when given, a timeline semaphore value.
  void submit(VkCommandBuffer cmd, VkFence fence, VkSemaphore timeline = VK_NULL_HANDLE,
              uint64_t signal_value = 0);
  // A one-off command buffer: record(cmd) then submit and wait (transfers, small set-up work).
  template <typename F>
  void run_once(F&& record, const char* what);
  VkCommandPool command_pool() const { return pool_; }

  // Labels a Vulkan object for RenderDoc / validation messages when VK_EXT_debug_utils is on.
  void name_object(VkObjectType type, uint64_t handle, const std::string& name) const;

  void wait_idle() const;

  // Waits for a fence this context's queue will signal, at most ContextOptions::fence_timeout_ms. A
  // timeout or a lost device throws VulkanError (VK_TIMEOUT / VK_ERROR_DEVICE_LOST) whose context is
  // `what`, the submission's name, and marks the context stalled.
  void wait_for_fence(VkFence fence, const std::string& what);
  // A wait timed out or the device was lost: teardown then waits at most fence_timeout_ms and leaves
  // objects the device may still use to the driver instead of hanging or freeing them under it.
  bool stalled() const { return stalled_; }
  // Waits (bounded) until every submission so far has finished; false on timeout or a lost device.
  bool drain_queue();

 private:
  void finish_setup(const void* enabled_features, const std::vector<std::string>& extensions);
  void record_and_run(void (*fn)(void*, VkCommandBuffer), void* user, const char* what);

  ContextOptions options_;
  std::unique_ptr<Instance> instance_;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  bool owns_device_ = false;
  DeviceCaps caps_;
  bool push_descriptors_ = false;
  bool cpu_kernels_ = false;
  std::array<uint32_t, 3> wg_limit_{};
  VkCommandPool pool_ = VK_NULL_HANDLE;
  std::atomic<bool> stalled_{false};
  std::mutex queue_mutex_;
  std::mutex pool_mutex_;
  std::unique_ptr<MemoryAllocator> memory_;
  std::unique_ptr<PipelineCache> pipelines_;
  std::unique_ptr<Profiler> profiler_;
};

template <typename F>
void Context::run_once(F&& record, const char* what) {
  record_and_run([](void* u, VkCommandBuffer c) { (*static_cast<F*>(u))(c); }, &record, what);
}

// Enumerates devices for `uniplane devices` and selection: index, caps.
struct DeviceListing {
  uint32_t index;
  VkPhysicalDevice physical;
  uint32_t compute_queue_family;
  DeviceCaps caps;
};
std::vector<DeviceListing> list_devices(const Instance& instance);

// The device `selector` names (index or name substring), else discrete > integrated > virtual > CPU.
const DeviceListing& select_device(const std::vector<DeviceListing>& devices, const std::string& selector);

}  // namespace uniplane::vk
