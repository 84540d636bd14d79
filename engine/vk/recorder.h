// Records many dispatches into one command buffer. Per dispatch it binds resources (push descriptors,
// or a pooled descriptor set), checks them against the shader's reflected interface, inserts a barrier
// only on a real read/write hazard, and splits grids larger than maxComputeWorkGroupCount. It submits
// with a fence (and optionally signals a timeline semaphore), or records into a command buffer the
// caller owns and submits.
#pragma once

#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/vk/hazards.h"
#include "engine/vk/profiler.h"

namespace uniplane::vk {

class Buffer;
class Context;
struct Pipeline;

// One bound resource: a byte range of a buffer. For texel buffers `texel_format` picks the view's format
// (default: one 32-bit component of the shader's component type).
struct Arg {
  std::shared_ptr<Buffer> buffer;
  VkDeviceSize offset = 0;
  VkDeviceSize size = 0;  // bytes
  VkFormat texel_format = VK_FORMAT_UNDEFINED;
};

// What an op declares for the profiler (and for roofline reports).
struct OpStats {
  std::string name;
  std::string shape;
  double flops = 0;
  double bytes = 0;
};

struct Dispatch {
  const Pipeline* pipeline = nullptr;
  std::vector<Arg> args;  // one per binding, in binding order
  const void* push = nullptr;
  uint32_t push_size = 0;
  std::array<uint32_t, 3> groups{1, 1, 1};
  OpStats stats;
};

class Recorder {
 public:
  explicit Recorder(Context& ctx);  // owns its command buffer and fence
  Recorder(Context& ctx,
           VkCommandBuffer external);  // appends to a caller's command buffer (in recording state)
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  void dispatch(const Dispatch& d);
  template <typename Push>
  void dispatch(const Pipeline& p, std::vector<Arg> args, const Push& push, std::array<uint32_t, 3> groups,
                OpStats stats) {
    dispatch(Dispatch{&p, std::move(args), &push, uint32_t(sizeof(Push)), groups, std::move(stats)});
  }
  void copy(const Arg& src, const Arg& dst);  // byte copy, sizes must match
  // vkCmdFillBuffer (size multiple of 4); `shape` names it in profiles (default: its byte count).
  void fill(const Arg& dst, uint32_t word, const std::string& shape = "");
  void barrier();  // unconditional compute/transfer memory barrier

  // Owned mode.
  void submit(VkSemaphore timeline = VK_NULL_HANDLE, uint64_t signal_value = 0);
  void wait();  // waits for the fence, collects timestamps, and makes the recorder reusable
  void submit_and_wait() {
    submit();
    wait();
  }
  // External mode: call after the caller's submission has completed, to collect profiling results and
  // release the resources kept alive for the recorded commands.
  void finished();

  VkCommandBuffer command_buffer() const { return cmd_; }
  uint32_t dispatch_count() const { return dispatches_; }
  uint32_t barrier_count() const { return barriers_; }
  bool empty() const { return dispatches_ == 0 && transfers_ == 0; }

 private:
  void begin();
  void ensure_recording();
  void hazard_barrier(std::span<const BufferRange> reads, std::span<const BufferRange> writes);
  void emit_barrier();
  void leading_barrier();
  VkDescriptorSet allocate_set(VkDescriptorSetLayout layout, const std::vector<VkDescriptorType>& types);
  // Writes one timestamp after the work of `stage`; returns its query index.
  uint32_t timestamp(VkPipelineStageFlagBits stage = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
  // Records a transfer command (`record` writes it) with the barrier its ranges need; profiled like a
  // dispatch (alone between barriers, timed, listed as `name`) when the context has a profiler.
  template <typename F>
  void transfer(std::span<const BufferRange> reads, std::span<const BufferRange> writes, const char* name,
                const std::string& shape, double bytes, F&& record);
  void collect();
  void reset();
  std::string submission_name() const;  // for errors: what the fence being waited for covers

  Context& ctx_;
  bool external_ = false;
  bool recording_ = false;
  bool submitted_ = false;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  HazardTracker hazards_;
  uint32_t dispatches_ = 0, barriers_ = 0, transfers_ = 0;
  std::string first_op_, last_op_;  // labels of the first and last dispatch recorded
  std::vector<std::shared_ptr<Buffer>> keep_alive_;
  std::vector<VkDescriptorPool> pools_;
  uint32_t pool_used_ = 0;  // sets taken from pools_.back()
  // Profiling: query pools of kQueriesPerPool each, and what each timestamp pair belongs to.
  std::vector<VkQueryPool> query_pools_;
  uint32_t queries_ = 0;
  std::vector<ProfiledDispatch> pending_;
  std::vector<std::pair<uint32_t, uint32_t>> pending_queries_;
};

}  // namespace uniplane::vk
