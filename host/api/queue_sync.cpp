#include "host/api/queue_sync.h"

#include <cstring>
#include <string>

#include "engine/tensor.h"
#include "engine/vk/buffer.h"
#include "engine/vk/vk_check.h"

namespace uniplane::api {

QueueSync::QueueSync(vk::Context& ctx) : ctx_(ctx) {
  VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pi.queueFamilyIndex = ctx.queue_family();
  UP_VK(vkCreateCommandPool(ctx.device(), &pi, nullptr, &pool_), "creating the reconstructor's command pool");
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  if (const VkResult r = vkCreateFence(ctx.device(), &fi, nullptr, &fence_); r != VK_SUCCESS) {
    vkDestroyCommandPool(ctx.device(), pool_, nullptr);
    vk::check(r, "vkCreateFence", "creating the reconstructor's fence");
  }
}

QueueSync::~QueueSync() {
  // After a timed-out wait (an app semaphore never signalled) the fence may still be pending.
  if (ctx_.stalled() && vkWaitForFences(ctx_.device(), 1, &fence_, VK_TRUE, 0) != VK_SUCCESS &&
      !ctx_.drain_queue())
    return;  // left to the driver: the device may still use the fence and the pool's command buffers
  vkDestroyFence(ctx_.device(), fence_, nullptr);
  vkDestroyCommandPool(ctx_.device(), pool_, nullptr);
}

void QueueSync::submit_and_wait(VkCommandBuffer cmd, const std::vector<TimelineValue>& waits,
                                const std::vector<TimelineValue>& signals, const std::string& what) {
  std::vector<VkSemaphore> wait_sems, signal_sems;
  std::vector<uint64_t> wait_values, signal_values;
  for (const TimelineValue& w : waits) wait_sems.push_back(w.semaphore), wait_values.push_back(w.value);
  for (const TimelineValue& s : signals) signal_sems.push_back(s.semaphore), signal_values.push_back(s.value);
  // The app's work may be anywhere in its pipeline: wait before every stage.
  const std::vector<VkPipelineStageFlags> stages(waits.size(), VK_PIPELINE_STAGE_ALL_COMMANDS_BIT);
  VkTimelineSemaphoreSubmitInfo ti{VK_STRUCTURE_TYPE_TIMELINE_SEMAPHORE_SUBMIT_INFO};
  ti.waitSemaphoreValueCount = uint32_t(wait_values.size());
  ti.pWaitSemaphoreValues = wait_values.data();
  ti.signalSemaphoreValueCount = uint32_t(signal_values.size());
  ti.pSignalSemaphoreValues = signal_values.data();
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.pNext = &ti;
  si.waitSemaphoreCount = uint32_t(wait_sems.size());
  si.pWaitSemaphores = wait_sems.data();
  si.pWaitDstStageMask = stages.data();
  si.signalSemaphoreCount = uint32_t(signal_sems.size());
  si.pSignalSemaphores = signal_sems.data();
  si.commandBufferCount = cmd ? 1 : 0;
  si.pCommandBuffers = &cmd;
  UP_VK(vkResetFences(ctx_.device(), 1, &fence_), "resetting the reconstructor's fence");
  UP_VK(vkQueueSubmit(ctx_.queue(), 1, &si, fence_), what);
  ctx_.wait_for_fence(fence_, what);
}

namespace {

std::string waiting_for(const std::vector<TimelineValue>& waits) {
  std::string what = "waiting for the app's timeline semaphores";
  for (const TimelineValue& w : waits) what += ", value " + std::to_string(w.value);
  return what;
}

}  // namespace

void QueueSync::wait(const std::vector<TimelineValue>& waits) {
  if (!waits.empty()) submit_and_wait(VK_NULL_HANDLE, waits, {}, waiting_for(waits));
}

void QueueSync::signal(const std::vector<TimelineValue>& signals) {
  if (!signals.empty())
    submit_and_wait(VK_NULL_HANDLE, {}, signals, "signalling the app's timeline semaphores");
}

std::vector<uint8_t> QueueSync::read_buffer(VkBuffer buffer, VkDeviceSize offset, size_t bytes,
                                            const std::vector<TimelineValue>& waits) {
  Tensor staging = Tensor::empty(ctx_, {int64_t((bytes + 3) / 4)}, DType::u32, "app_frame_copy");
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  UP_VK(vkAllocateCommandBuffers(ctx_.device(), &ai, &cmd), "copying a frame from the app's buffer");
  struct Free {
    const vk::Context& ctx;
    VkCommandPool p;
    VkCommandBuffer c;
    ~Free() {
      if (!ctx.stalled()) vkFreeCommandBuffers(ctx.device(), p, 1, &c);  // else it may still be pending
    }
  } free_cmd{ctx_, pool_, cmd};
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  UP_VK(vkBeginCommandBuffer(cmd, &bi), "copying a frame from the app's buffer");
  VkBufferCopy region{offset, staging.offset(), bytes};
  vkCmdCopyBuffer(cmd, buffer, staging.buffer()->handle(), 1, &region);
  // The engine's download that follows reads the copy (a transfer, or the host through a mapping).
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_HOST_READ_BIT | VK_ACCESS_SHADER_READ_BIT;
  vkCmdPipelineBarrier(
      cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
      VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_HOST_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0,
      1, &mb, 0, nullptr, 0, nullptr);
  UP_VK(vkEndCommandBuffer(cmd), "copying a frame from the app's buffer");
  submit_and_wait(cmd, waits, {}, "copying a frame from the app's buffer, " + waiting_for(waits));
  const std::vector<uint32_t> words = staging.download<uint32_t>();
  std::vector<uint8_t> out(bytes);
  std::memcpy(out.data(), words.data(), bytes);
  return out;
}

void check_sync(const vk::Context& ctx, bool adopted, const GpuSync& sync) {
  if (sync.wait.empty() && sync.signal.empty()) return;
  if (!adopted)
    throw Error(
        "GpuSync: timeline semaphores need the app's device (Reconstructor(AppDevice, ...)); this "
        "reconstructor owns its device");
  if (!ctx.caps().timeline_semaphore)
    throw Error(
        "GpuSync: the adopted device did not enable timeline semaphores (Vulkan 1.2 timelineSemaphore in "
        "AppDevice::enabled_features)");
  for (const auto* list : {&sync.wait, &sync.signal})
    for (const TimelineValue& t : *list)
      if (!t.semaphore) throw Error("GpuSync: a null VkSemaphore");
}

}  // namespace uniplane::api
