#include "engine/vk/buffer.h"

#include <algorithm>

#include "engine/vk/context.h"
#include "engine/vk/vk_check.h"

namespace uniplane::vk {

Buffer::Buffer(Context& ctx, VkDeviceSize size, std::string name, const BufferOptions& options)
    : ctx_(ctx), size_(size), name_(std::move(name)) {
  const DeviceCaps& caps = ctx.caps();
  const std::string what = "buffer '" + name_ + "' (" + std::to_string(size) + " bytes)";
  if (size == 0) throw Error("cannot create " + what + ": size is zero");
  if (options.kind == MemoryKind::device && !options.allow_over_storage_range &&
      size > caps.max_storage_buffer_range)
    throw Error("cannot create " + what + ": larger than the device's maxStorageBufferRange (" +
                std::to_string(caps.max_storage_buffer_range) +
                " bytes); split the tensor or use an op that binds sub-ranges");
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = size;
  bi.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  if (options.kind == MemoryKind::device)
    bi.usage |= VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
                VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT;
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  UP_VK(vkCreateBuffer(ctx.device(), &bi, nullptr, &buffer_), "creating " + what);
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(ctx.device(), buffer_, &req);
  try {
    alloc_ = ctx.memory().allocate(req, options.kind, what);
    UP_VK(vkBindBufferMemory(ctx.device(), buffer_, alloc_.memory, alloc_.offset),
          "binding memory to " + what);
  } catch (...) {
    if (alloc_.valid()) ctx.memory().release(alloc_);
    vkDestroyBuffer(ctx.device(), buffer_, nullptr);
    throw;
  }
  ctx.name_object(VK_OBJECT_TYPE_BUFFER, reinterpret_cast<uint64_t>(buffer_), name_);
}

Buffer::~Buffer() {
  for (const View& v : views_) vkDestroyBufferView(ctx_.device(), v.view, nullptr);
  vkDestroyBuffer(ctx_.device(), buffer_, nullptr);
  ctx_.memory().release(alloc_);
}

VkBufferView Buffer::texel_view(VkFormat format, VkDeviceSize offset, VkDeviceSize range) {
  std::lock_guard<std::mutex> lock(views_mutex_);
  for (const View& v : views_)
    if (v.format == format && v.offset == offset && v.range == range) return v.view;
  VkBufferViewCreateInfo vi{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  vi.buffer = buffer_;
  vi.format = format;
  vi.offset = offset;
  vi.range = range;
  VkBufferView view = VK_NULL_HANDLE;
  UP_VK(vkCreateBufferView(ctx_.device(), &vi, nullptr, &view),
        "creating a texel view of buffer '" + name_ + "' at offset " + std::to_string(offset));
  views_.push_back({format, offset, range, view});
  return view;
}

namespace {
VkMappedMemoryRange mapped_range(const Allocation& a, VkDeviceSize offset, VkDeviceSize size,
                                 VkDeviceSize atom) {
  VkMappedMemoryRange r{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
  r.memory = a.memory;
  const VkDeviceSize begin = (a.offset + offset) / atom * atom;
  const VkDeviceSize end = std::min(a.offset + a.size, (a.offset + offset + size + atom - 1) / atom * atom);
  r.offset = begin;
  r.size = end - begin;
  return r;
}
}  // namespace

void Buffer::flush(VkDeviceSize offset, VkDeviceSize size) const {
  if (!alloc_.mapped || alloc_.coherent) return;
  VkMappedMemoryRange r = mapped_range(alloc_, offset, size, ctx_.memory().non_coherent_atom());
  UP_VK(vkFlushMappedMemoryRanges(ctx_.device(), 1, &r), "flushing buffer '" + name_ + "'");
}

void Buffer::invalidate(VkDeviceSize offset, VkDeviceSize size) const {
  if (!alloc_.mapped || alloc_.coherent) return;
  VkMappedMemoryRange r = mapped_range(alloc_, offset, size, ctx_.memory().non_coherent_atom());
  UP_VK(vkInvalidateMappedMemoryRanges(ctx_.device(), 1, &r), "invalidating buffer '" + name_ + "'");
}

}  // namespace uniplane::vk
