#include "engine/vk/recorder.h"

#include <algorithm>
#include <cstring>
#include <iostream>

#include "engine/vk/buffer.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"
#include "engine/vk/vk_check.h"

namespace uniplane::vk {

namespace {

constexpr uint32_t kQueriesPerPool = 1024;
constexpr uint32_t kSetsPerPool = 256;

VkFormat default_texel_format(const BindingInfo& b) {
  if (b.kind == DescriptorKind::storage_texel_buffer) {
    switch (b.image_format) {  // SPIR-V ImageFormat
      case 1:
        return VK_FORMAT_R32G32B32A32_SFLOAT;
      case 3:
        return VK_FORMAT_R32_SFLOAT;
      case 6:
        return VK_FORMAT_R32G32_SFLOAT;
      case 21:
        return VK_FORMAT_R32G32B32A32_SINT;
      case 24:
        return VK_FORMAT_R32_SINT;
      case 30:
        return VK_FORMAT_R32G32B32A32_UINT;
      case 33:
        return VK_FORMAT_R32_UINT;
      default:
        return VK_FORMAT_UNDEFINED;
    }
  }
  switch (b.component) {
    case ComponentKind::float_:
      return VK_FORMAT_R32_SFLOAT;
    case ComponentKind::int_:
      return VK_FORMAT_R32_SINT;
    default:
      return VK_FORMAT_R32_UINT;
  }
}

uint32_t texel_bytes(VkFormat f) {
  switch (f) {
    case VK_FORMAT_R32_SFLOAT:
    case VK_FORMAT_R32_SINT:
    case VK_FORMAT_R32_UINT:
      return 4;
    case VK_FORMAT_R32G32_SFLOAT:
    case VK_FORMAT_R32G32_SINT:
    case VK_FORMAT_R32G32_UINT:
      return 8;
    case VK_FORMAT_R32G32B32A32_SFLOAT:
    case VK_FORMAT_R32G32B32A32_SINT:
    case VK_FORMAT_R32G32B32A32_UINT:
      return 16;
    case VK_FORMAT_R16G16B16A16_SFLOAT:
      return 8;
    case VK_FORMAT_R16_SFLOAT:
      return 2;
    default:
      return 0;
  }
}

}  // namespace

Recorder::Recorder(Context& ctx) : ctx_(ctx) {
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = ctx.command_pool();
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  UP_VK(vkAllocateCommandBuffers(ctx.device(), &ai, &cmd_), "allocating a command buffer for a recorder");
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkResult r = vkCreateFence(ctx.device(), &fi, nullptr, &fence_);
  if (r != VK_SUCCESS) {
    vkFreeCommandBuffers(ctx.device(), ctx.command_pool(), 1, &cmd_);
    check(r, "vkCreateFence", "creating a recorder's fence");
  }
}

Recorder::Recorder(Context& ctx, VkCommandBuffer external)
    : ctx_(ctx), external_(true), recording_(true), cmd_(external) {
  if (!external) throw Error("Recorder: the caller's command buffer is null");
  leading_barrier();
}

Recorder::~Recorder() {
  if (!external_ && submitted_) {
    try {
      ctx_.wait_for_fence(fence_, submission_name());
    } catch (const Error& e) {
      // Past here the buffers the submission uses may be freed (their tensors are gone when this runs
      // while unwinding): the device gets a bounded grace period to finish first.
      if (!ctx_.drain_queue()) {
        // Still running: the command buffer, its fence, descriptor pools and buffers are left to the
        // driver rather than freed under it.
        std::cerr << "uniplane: " << e.what() << "\n";
        (void)new std::vector<std::shared_ptr<Buffer>>(std::move(keep_alive_));
        return;
      }
    }
  }
  for (VkDescriptorPool p : pools_) vkDestroyDescriptorPool(ctx_.device(), p, nullptr);
  for (VkQueryPool q : query_pools_) vkDestroyQueryPool(ctx_.device(), q, nullptr);
  if (!external_) {
    vkDestroyFence(ctx_.device(), fence_, nullptr);
    vkFreeCommandBuffers(ctx_.device(), ctx_.command_pool(), 1, &cmd_);
  }
}

void Recorder::begin() {
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  UP_VK(vkBeginCommandBuffer(cmd_, &bi), "beginning a command buffer");
  recording_ = true;
  leading_barrier();
}

// Work of earlier submissions on the queue is ordered but not made visible without a barrier.
void Recorder::leading_barrier() {
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_HOST_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                     VK_ACCESS_TRANSFER_WRITE_BIT;
  vkCmdPipelineBarrier(
      cmd_,
      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_HOST_BIT,
      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &mb, 0, nullptr, 0,
      nullptr);
}

void Recorder::ensure_recording() {
  if (submitted_) throw Error("Recorder: cannot record after submit() until wait() has returned");
  if (!recording_) begin();
}

void Recorder::emit_barrier() {
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                     VK_ACCESS_TRANSFER_WRITE_BIT;
  const VkPipelineStageFlags stages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  vkCmdPipelineBarrier(cmd_, stages, stages, 0, 1, &mb, 0, nullptr, 0, nullptr);
  hazards_.clear();
  ++barriers_;
}

void Recorder::barrier() {
  ensure_recording();
  emit_barrier();
}

void Recorder::hazard_barrier(std::span<const BufferRange> reads, std::span<const BufferRange> writes) {
  if (hazards_.needs_barrier(reads, writes)) emit_barrier();
  hazards_.add(reads, writes);
}

VkDescriptorSet Recorder::allocate_set(VkDescriptorSetLayout layout,
                                       const std::vector<VkDescriptorType>& types) {
  (void)types;
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (pools_.empty() || pool_used_ >= kSetsPerPool || attempt == 1) {
      // Generous per-type counts so a pool of 256 sets never runs out of descriptors first.
      const VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kSetsPerPool * 8},
                                            {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, kSetsPerPool * 2},
                                            {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, kSetsPerPool * 8},
                                            {VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, kSetsPerPool * 4}};
      VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
      pi.maxSets = kSetsPerPool;
      pi.poolSizeCount = 4;
      pi.pPoolSizes = sizes;
      VkDescriptorPool pool = VK_NULL_HANDLE;
      UP_VK(vkCreateDescriptorPool(ctx_.device(), &pi, nullptr, &pool), "creating a descriptor pool");
      pools_.push_back(pool);
      pool_used_ = 0;
    }
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = pools_.back();
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &layout;
    VkDescriptorSet set = VK_NULL_HANDLE;
    const VkResult r = vkAllocateDescriptorSets(ctx_.device(), &ai, &set);
    if (r == VK_SUCCESS) {
      ++pool_used_;
      return set;
    }
    if (r != VK_ERROR_OUT_OF_POOL_MEMORY && r != VK_ERROR_FRAGMENTED_POOL)
      check(r, "vkAllocateDescriptorSets", "allocating a descriptor set");
  }
  throw Error("allocating a descriptor set failed twice on a fresh pool");
}

uint32_t Recorder::timestamp(VkPipelineStageFlagBits stage) {
  if (queries_ % kQueriesPerPool == 0 && queries_ / kQueriesPerPool >= query_pools_.size()) {
    VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = kQueriesPerPool;
    VkQueryPool pool = VK_NULL_HANDLE;
    UP_VK(vkCreateQueryPool(ctx_.device(), &qi, nullptr, &pool), "creating a timestamp query pool");
    query_pools_.push_back(pool);
  }
  if (queries_ % kQueriesPerPool == 0)
    vkCmdResetQueryPool(cmd_, query_pools_[queries_ / kQueriesPerPool], 0, kQueriesPerPool);
  vkCmdWriteTimestamp(cmd_, stage, query_pools_[queries_ / kQueriesPerPool], queries_ % kQueriesPerPool);
  return queries_++;
}

void Recorder::dispatch(const Dispatch& d) {
  if (!d.pipeline) throw Error("Recorder::dispatch: no pipeline");
  const Pipeline& p = *d.pipeline;
  const ShaderInterface& iface = p.iface;
  const std::string who = "dispatch of '" + p.name + "' (" + d.stats.name + " " + d.stats.shape + ")";
  if (d.args.size() != iface.bindings.size())
    throw Error(who + ": " + std::to_string(d.args.size()) + " resources given, the shader binds " +
                std::to_string(iface.bindings.size()));
  if (iface.push_constant_bytes > 0 &&
      (d.push_size < iface.push_constant_bytes || d.push_size > (iface.push_constant_bytes + 15) / 16 * 16))
    throw Error(who + ": push-constant block is " + std::to_string(d.push_size) +
                " bytes, the shader declares " + std::to_string(iface.push_constant_bytes));
  ensure_recording();

  const DeviceCaps& caps = ctx_.caps();
  std::vector<BufferRange> reads, writes;
  std::vector<VkWriteDescriptorSet> writes_ds(d.args.size());
  std::vector<VkDescriptorBufferInfo> infos(d.args.size());
  std::vector<VkBufferView> views(d.args.size());
  for (size_t i = 0; i < d.args.size(); ++i) {
    const Arg& a = d.args[i];
    const BindingInfo& b = iface.bindings[i];
    const std::string where = who + ", binding " + std::to_string(b.binding) + " '" + b.name + "'";
    if (!a.buffer) throw Error(where + ": no buffer");
    if (a.size == 0 || a.offset + a.size > a.buffer->size())
      throw Error(where + ": range [" + std::to_string(a.offset) + ", " + std::to_string(a.offset + a.size) +
                  ") is outside buffer '" + a.buffer->name() + "' of " + std::to_string(a.buffer->size()) +
                  " bytes");
    VkWriteDescriptorSet& w = writes_ds[i];
    w.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    w.dstBinding = b.binding;
    w.descriptorCount = 1;
    w.descriptorType = p.descriptor_types[i];
    if (b.kind == DescriptorKind::storage_buffer || b.kind == DescriptorKind::uniform_buffer) {
      if (a.offset % caps.min_storage_buffer_offset_alignment)
        throw Error(where + ": offset " + std::to_string(a.offset) + " is not a multiple of " +
                    std::to_string(caps.min_storage_buffer_offset_alignment) +
                    " (minStorageBufferOffsetAlignment)");
      if (a.size > caps.max_storage_buffer_range)
        throw Error(where + ": " + std::to_string(a.size) + " bytes exceed maxStorageBufferRange (" +
                    std::to_string(caps.max_storage_buffer_range) + "); the op must split this tensor");
      infos[i] = {a.buffer->handle(), a.offset, a.size};
      w.pBufferInfo = &infos[i];
    } else {
      const VkFormat fmt = a.texel_format != VK_FORMAT_UNDEFINED ? a.texel_format : default_texel_format(b);
      const uint32_t tb = texel_bytes(fmt);
      if (!tb) throw Error(where + ": unsupported texel format");
      if (a.offset % caps.min_texel_buffer_offset_alignment)
        throw Error(where + ": offset " + std::to_string(a.offset) + " is not a multiple of " +
                    std::to_string(caps.min_texel_buffer_offset_alignment) +
                    " (minTexelBufferOffsetAlignment)");
      const VkDeviceSize range = a.size / tb * tb;
      if (range == 0) throw Error(where + ": range is smaller than one texel");
      if (range / tb > caps.max_texel_buffer_elements)
        throw Error(where + ": " + std::to_string(range / tb) + " texels exceed maxTexelBufferElements");
      views[i] = a.buffer->texel_view(fmt, a.offset, range);
      w.pTexelBufferView = &views[i];
    }
    const BufferRange r{a.buffer->handle(), a.offset, a.offset + a.size};
    if (b.reads) reads.push_back(r);
    if (b.writes) writes.push_back(r);
    keep_alive_.push_back(a.buffer);
  }

  Profiler* prof = ctx_.profiler();
  if (prof)
    emit_barrier();  // profiled dispatches run alone, so each timestamp pair measures one op
  else
    hazard_barrier(reads, writes);
  if (prof) hazards_.add(reads, writes);

  const Instance& inst = ctx_.instance_info();
  if (inst.cmd_begin_label) {
    VkDebugUtilsLabelEXT label{VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
    const std::string text = d.stats.name.empty() ? p.name : d.stats.name + " " + d.stats.shape;
    label.pLabelName = text.c_str();
    inst.cmd_begin_label(cmd_, &label);
  }
  uint32_t q0 = 0;
  if (prof) q0 = timestamp();

  vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
  if (!writes_ds.empty()) {
    if (ctx_.push_descriptors()) {
      ctx_.cmd_push_descriptor_set(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout, 0,
                                   uint32_t(writes_ds.size()), writes_ds.data());
    } else {
      VkDescriptorSet set = allocate_set(p.set_layout, p.descriptor_types);
      for (auto& w : writes_ds) w.dstSet = set;
      vkUpdateDescriptorSets(ctx_.device(), uint32_t(writes_ds.size()), writes_ds.data(), 0, nullptr);
      vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout, 0, 1, &set, 0, nullptr);
    }
  }
  if (iface.push_constant_bytes > 0)
    vkCmdPushConstants(cmd_, p.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, iface.push_constant_bytes, d.push);

  // Grids over the device's workgroup-count limit are split; gl_WorkGroupID keeps counting across parts.
  const auto lim = ctx_.workgroup_count_limit();
  for (uint32_t z = 0; z < d.groups[2]; z += lim[2])
    for (uint32_t y = 0; y < d.groups[1]; y += lim[1])
      for (uint32_t x = 0; x < d.groups[0]; x += lim[0]) {
        const uint32_t cx = std::min(lim[0], d.groups[0] - x), cy = std::min(lim[1], d.groups[1] - y),
                       cz = std::min(lim[2], d.groups[2] - z);
        if (x == 0 && y == 0 && z == 0)
          vkCmdDispatch(cmd_, cx, cy, cz);
        else
          vkCmdDispatchBase(cmd_, x, y, z, cx, cy, cz);
      }

  if (prof) {
    const uint32_t q1 = timestamp();
    ProfiledDispatch e;
    e.name = d.stats.name.empty() ? p.name : d.stats.name;
    e.shape = d.stats.shape;
    e.shader = p.name;
    e.flops = d.stats.flops;
    e.bytes = d.stats.bytes;
    pending_.push_back(std::move(e));
    pending_queries_.push_back({q0, q1});
  }
  if (inst.cmd_end_label) inst.cmd_end_label(cmd_);
  last_op_ = d.stats.name.empty() ? p.name : d.stats.name + " " + d.stats.shape;
  if (dispatches_ == 0) first_op_ = last_op_;
  ++dispatches_;
}

template <typename F>
void Recorder::transfer(std::span<const BufferRange> reads, std::span<const BufferRange> writes,
                        const char* name, const std::string& shape, double bytes, F&& record) {
  ensure_recording();
  Profiler* prof = ctx_.profiler();
  if (prof) {
    emit_barrier();
    hazards_.add(reads, writes);
  } else {
    hazard_barrier(reads, writes);
  }
  const uint32_t q0 = prof ? timestamp(VK_PIPELINE_STAGE_TRANSFER_BIT) : 0;
  record();
  if (prof) {
    const uint32_t q1 = timestamp(VK_PIPELINE_STAGE_TRANSFER_BIT);
    ProfiledDispatch e;
    e.name = name;
    e.shape = shape;
    e.shader = std::string("vkCmd") + (std::string(name) == "fill" ? "FillBuffer" : "CopyBuffer");
    e.bytes = bytes;
    pending_.push_back(std::move(e));
    pending_queries_.push_back({q0, q1});
  }
  ++transfers_;
}

void Recorder::copy(const Arg& src, const Arg& dst) {
  if (!src.buffer || !dst.buffer || src.size != dst.size || src.offset + src.size > src.buffer->size() ||
      dst.offset + dst.size > dst.buffer->size())
    throw Error("Recorder::copy: ranges are empty, differ in size or fall outside their buffers");
  const BufferRange r{src.buffer->handle(), src.offset, src.offset + src.size};
  const BufferRange w{dst.buffer->handle(), dst.offset, dst.offset + dst.size};
  transfer(std::span(&r, 1), std::span(&w, 1), "copy", std::to_string(src.size) + " B",
           2.0 * double(src.size), [&] {
             const VkBufferCopy region{src.offset, dst.offset, src.size};
             vkCmdCopyBuffer(cmd_, src.buffer->handle(), dst.buffer->handle(), 1, &region);
           });
  keep_alive_.push_back(src.buffer);
  keep_alive_.push_back(dst.buffer);
}

void Recorder::fill(const Arg& dst, uint32_t word, const std::string& shape) {
  if (!dst.buffer || dst.size % 4 || dst.offset % 4 || dst.offset + dst.size > dst.buffer->size())
    throw Error("Recorder::fill: range must be 4-byte aligned and inside the buffer");
  const BufferRange w{dst.buffer->handle(), dst.offset, dst.offset + dst.size};
  transfer({}, std::span(&w, 1), "fill", shape.empty() ? std::to_string(dst.size) + " B" : shape,
           double(dst.size),
           [&] { vkCmdFillBuffer(cmd_, dst.buffer->handle(), dst.offset, dst.size, word); });
  keep_alive_.push_back(dst.buffer);
}

void Recorder::submit(VkSemaphore timeline, uint64_t signal_value) {
  if (external_)
    throw Error("Recorder::submit: this recorder appends to the caller's command buffer; submit it there");
  ensure_recording();
  // Device writes must be visible to the host once the fence signals.
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
  UP_VK(vkEndCommandBuffer(cmd_),
        "ending a command buffer of " + std::to_string(dispatches_) + " dispatches");
  recording_ = false;
  ctx_.submit(cmd_, fence_, timeline, signal_value);
  submitted_ = true;
}

void Recorder::wait() {
  if (external_) throw Error("Recorder::wait: external recorders are finished with finished()");
  if (!submitted_) return;
  ctx_.wait_for_fence(fence_, submission_name());
  submitted_ = false;
  collect();
  UP_VK(vkResetFences(ctx_.device(), 1, &fence_), "resetting a fence");
  UP_VK(vkResetCommandBuffer(cmd_, 0), "resetting a command buffer");
  reset();
}

std::string Recorder::submission_name() const {
  std::string s = "waiting for a submission of " + std::to_string(dispatches_) + " dispatches and " +
                  std::to_string(transfers_) + " transfers";
  if (!first_op_.empty()) s += " (first '" + first_op_ + "', last '" + last_op_ + "')";
  return s;
}

void Recorder::finished() {
  if (!external_) throw Error("Recorder::finished is for recorders on a caller's command buffer; use wait()");
  collect();
  reset();
}

void Recorder::collect() {
  Profiler* prof = ctx_.profiler();
  if (!prof || pending_.empty()) return;
  std::vector<uint64_t> ticks(queries_);
  for (uint32_t i = 0; i < query_pools_.size() && i * kQueriesPerPool < queries_; ++i) {
    const uint32_t n = std::min(kQueriesPerPool, queries_ - i * kQueriesPerPool);
    UP_VK(vkGetQueryPoolResults(ctx_.device(), query_pools_[i], 0, n, n * sizeof(uint64_t),
                                ticks.data() + i * kQueriesPerPool, sizeof(uint64_t),
                                VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
          "reading timestamps");
  }
  const auto& caps = ctx_.caps();
  const uint64_t mask = caps.timestamp_valid_bits >= 64 ? ~0ull : ((1ull << caps.timestamp_valid_bits) - 1);
  const uint64_t submission = prof->next_submission();
  for (size_t k = 0; k < pending_.size(); ++k) {
    const uint64_t t0 = ticks[pending_queries_[k].first] & mask,
                   t1 = ticks[pending_queries_[k].second] & mask;
    pending_[k].begin_ns = double(t0) * caps.timestamp_period_ns;
    pending_[k].end_ns = double(t1 >= t0 ? t1 : t0) * caps.timestamp_period_ns;
    pending_[k].submission = submission;
  }
  prof->add(std::move(pending_));
}

void Recorder::reset() {
  pending_.clear();
  pending_queries_.clear();
  queries_ = 0;
  keep_alive_.clear();
  hazards_.clear();
  for (VkDescriptorPool p : pools_) vkResetDescriptorPool(ctx_.device(), p, 0);
  if (pools_.size() > 1) {  // keep one pool for reuse
    for (size_t i = 1; i < pools_.size(); ++i) vkDestroyDescriptorPool(ctx_.device(), pools_[i], nullptr);
    pools_.resize(1);
  }
  pool_used_ = 0;
  dispatches_ = barriers_ = transfers_ = 0;
  first_op_.clear();
  last_op_.clear();
}

}  // namespace uniplane::vk
