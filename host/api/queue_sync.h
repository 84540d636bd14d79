// The library API's submissions of its own on the engine's queue: waiting for and signalling the app's
// timeline semaphores, and copying frames out of the app's VkBuffers. Every submission here is waited
// for on the host before the call returns.
#pragma once

#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/vk/context.h"
#include "uniplane/reconstructor.h"

namespace uniplane::api {

class QueueSync {
 public:
  explicit QueueSync(vk::Context& ctx);
  ~QueueSync();
  QueueSync(const QueueSync&) = delete;
  QueueSync& operator=(const QueueSync&) = delete;

  // One batch that waits (on the GPU, before all commands) for every value of `waits`, then runs nothing;
  // returns when it has completed. No-op without waits.
  void wait(const std::vector<TimelineValue>& waits);
  // One batch without commands that signals every value (all earlier work of the engine has completed).
  void signal(const std::vector<TimelineValue>& signals);
  // `bytes` bytes of the app's buffer from `offset`, copied by the engine's queue after `waits`.
  std::vector<uint8_t> read_buffer(VkBuffer buffer, VkDeviceSize offset, size_t bytes,
                                   const std::vector<TimelineValue>& waits);

 private:
  // One batch (cmd may be null) that waits for `waits` before every stage and signals `signals` after;
  // returns when it has completed. `what` names it in errors.
  void submit_and_wait(VkCommandBuffer cmd, const std::vector<TimelineValue>& waits,
                       const std::vector<TimelineValue>& signals, const std::string& what);

  vk::Context& ctx_;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
};

// Error unless every semaphore is non-null and the device enabled timeline semaphores.
void check_sync(const vk::Context& ctx, bool adopted, const GpuSync& sync);

}  // namespace uniplane::api
