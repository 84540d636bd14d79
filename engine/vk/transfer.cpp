#include "engine/vk/transfer.h"

#include <cstring>

#include "engine/util/error.h"
#include "engine/vk/buffer.h"
#include "engine/vk/context.h"

namespace uniplane::vk {

namespace {

void check_range(const Buffer& b, VkDeviceSize offset, size_t bytes, const char* what) {
  if (offset + bytes > b.size())
    throw Error(std::string(what) + " of " + std::to_string(bytes) + " bytes at offset " +
                std::to_string(offset) + " overruns buffer '" + b.name() + "' (" + std::to_string(b.size()) +
                " bytes)");
}

void transfer_barrier(VkCommandBuffer cmd, VkAccessFlags src, VkAccessFlags dst, VkPipelineStageFlags from,
                      VkPipelineStageFlags to) {
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = src;
  mb.dstAccessMask = dst;
  vkCmdPipelineBarrier(cmd, from, to, 0, 1, &mb, 0, nullptr, 0, nullptr);
}

constexpr VkPipelineStageFlags kDeviceStages =
    VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
constexpr VkAccessFlags kDeviceWrites = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
constexpr VkAccessFlags kDeviceAccess = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                                        VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;

}  // namespace

void upload_bytes(Context& ctx, Buffer& dst, VkDeviceSize offset, const void* src, size_t bytes) {
  if (bytes == 0) return;
  check_range(dst, offset, bytes, "upload");
  if (dst.mapped()) {
    std::memcpy(static_cast<char*>(dst.mapped()) + offset, src, bytes);
    dst.flush(offset, bytes);
    return;
  }
  Buffer staging(ctx, bytes, "staging upload to " + dst.name(), {MemoryKind::staging});
  std::memcpy(staging.mapped(), src, bytes);
  staging.flush(0, bytes);
  ctx.run_once(
      [&](VkCommandBuffer cmd) {
        transfer_barrier(cmd, kDeviceWrites | VK_ACCESS_HOST_WRITE_BIT, kDeviceAccess,
                         kDeviceStages | VK_PIPELINE_STAGE_HOST_BIT, kDeviceStages);
        VkBufferCopy region{0, offset, bytes};
        vkCmdCopyBuffer(cmd, staging.handle(), dst.handle(), 1, &region);
      },
      "uploading through a staging buffer");
}

void download_bytes(Context& ctx, const Buffer& src, VkDeviceSize offset, void* dst, size_t bytes) {
  if (bytes == 0) return;
  check_range(src, offset, bytes, "download");
  if (src.mapped()) {
    src.invalidate(offset, bytes);
    std::memcpy(dst, static_cast<const char*>(src.mapped()) + offset, bytes);
    return;
  }
  Buffer staging(ctx, bytes, "staging download from " + src.name(), {MemoryKind::staging});
  ctx.run_once(
      [&](VkCommandBuffer cmd) {
        transfer_barrier(cmd, kDeviceWrites, kDeviceAccess, kDeviceStages, kDeviceStages);
        VkBufferCopy region{offset, 0, bytes};
        vkCmdCopyBuffer(cmd, src.handle(), staging.handle(), 1, &region);
        transfer_barrier(cmd, VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_HOST_READ_BIT,
                         VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT);
      },
      "downloading through a staging buffer");
  staging.invalidate(0, bytes);
  std::memcpy(dst, staging.mapped(), bytes);
}

}  // namespace uniplane::vk
