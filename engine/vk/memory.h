// Block suballocation of device memory: tensors get their own VkBuffer, but share a few large
// VkDeviceMemory blocks per memory type (first-fit with coalescing free lists). Host-visible blocks stay
// mapped for their whole life. Resources over block_size / 2 get a dedicated block; released dedicated
// blocks are kept in a small cache (a byte cap, oldest evicted first) and reused for a later request that
// fits within a stated slack, because the first touch of fresh memory is slow on CPU devices (lavapipe:
// ~60 ms of page faults for a 38 MB block), which a per-step temporary would pay every step. Reused
// memory holds whatever it held: nothing may assume fresh memory is zero (ops fill what they need).
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "engine/vk/caps.h"

namespace uniplane::vk {

enum class MemoryKind {
  device,   // tensors: device-local; also host-visible (mapped) on CPU / unified-memory devices
  staging,  // host-visible, coherent: transfers to and from device-only memory
};

struct MemoryOptions {
  VkDeviceSize block_size = VkDeviceSize(64) << 20;
  bool force_staging =
      false;  // keep tensors unmapped even where memory is host-visible (tests the staging path)
  // Released dedicated blocks kept for reuse, in bytes over all memory types (0: free them at once).
  VkDeviceSize dedicated_cache_bytes = VkDeviceSize(256) << 20;
  // A cached block of S bytes serves a request of R bytes when R <= S <= R + R * slack / 100.
  uint32_t dedicated_reuse_slack_percent = 25;
  // Most bytes of VkDeviceMemory held at once, cached blocks included (0: no limit). A block that would
  // pass it fails as vkAllocateMemory's VK_ERROR_OUT_OF_DEVICE_MEMORY, after the same cache drop and
  // retry, so a shared machine's share can be capped (and the out-of-memory path tested).
  VkDeviceSize budget_bytes = 0;
  // Fault injection for tests: the k-th VkDeviceMemory block this allocator asks for (1-based, counted
  // from its creation, MemoryStats::block_requests) fails as VK_ERROR_OUT_OF_DEVICE_MEMORY, its retry
  // after the cache drop included; later requests succeed again. 0: off.
  uint64_t fail_block_request = 0;
};

struct Allocation {
  uint32_t type_index = UINT32_MAX;  // pool index: (memory type, kind)
  uint32_t block = UINT32_MAX;
  VkDeviceSize offset = 0, size = 0;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  void* mapped = nullptr;  // null unless host-visible and mapped
  bool coherent = true;
  bool valid() const { return memory != VK_NULL_HANDLE; }
};

struct MemoryStats {
  // blocks and reserved_bytes include the cached (released, kept) dedicated blocks.
  uint64_t blocks = 0, reserved_bytes = 0, used_bytes = 0, peak_used_bytes = 0, live_allocations = 0;
  uint64_t peak_reserved_bytes = 0;  // most VkDeviceMemory held at once (since creation or reset_peaks)
  uint64_t cached_blocks = 0, cached_bytes = 0;
  uint64_t dedicated_allocations = 0;  // fresh dedicated VkDeviceMemory allocations
  uint64_t dedicated_reuses = 0;       // dedicated requests served from the cache
  uint64_t cache_evictions = 0;        // cached blocks freed (cap, trim, memory pressure)
  uint64_t block_requests = 0;         // fresh VkDeviceMemory blocks asked for (failed ones included)
  uint64_t failed_block_requests = 0;  // of those, the ones that failed (out of memory, injected faults)
};

class MemoryAllocator {
 public:
  MemoryAllocator(VkDevice device, VkPhysicalDevice physical, const DeviceCaps& caps,
                  const MemoryOptions& options);
  ~MemoryAllocator();
  MemoryAllocator(const MemoryAllocator&) = delete;
  MemoryAllocator& operator=(const MemoryAllocator&) = delete;

  // `what` names the resource in errors (e.g. "tensor 'gemm.C' (4.0 MiB)").
  Allocation allocate(const VkMemoryRequirements& req, MemoryKind kind, const std::string& what);
  void release(const Allocation& a);
  // Frees every cached dedicated block (also done on memory pressure and on destruction).
  void trim_cache();

  // Whether tensors (MemoryKind::device) are mapped directly, so uploads are a memcpy.
  bool device_memory_mapped() const { return device_mapped_; }
  MemoryStats stats() const;
  // Starts a new measurement window: the peaks become the current used and reserved bytes (per-stage
  // and per-fragment peaks).
  void reset_peaks();
  VkDeviceSize non_coherent_atom() const { return atom_; }

 private:
  struct Block {
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    void* mapped = nullptr;
    std::map<VkDeviceSize, VkDeviceSize> free;  // offset -> size
    uint64_t live = 0;
    bool dedicated = false;
    uint64_t cached_at = 0;  // 0: not cached; else the release sequence number (oldest evicted first)
  };
  struct TypePool {
    std::vector<Block> blocks;
  };

  uint32_t choose_type(uint32_t type_bits, MemoryKind kind, const std::string& what) const;
  uint32_t new_block(uint32_t type, MemoryKind kind, VkDeviceSize size, bool dedicated,
                     const std::string& what);
  // vkAllocateMemory; on out-of-memory, drops the cache and tries once more.
  VkDeviceMemory allocate_memory(uint32_t type, VkDeviceSize size, const std::string& what);
  uint32_t reuse_cached(uint32_t pool, VkDeviceSize size);
  void free_block(Block& b);
  void evict_cached(VkDeviceSize keep_at_most);  // oldest first, until the cache holds <= keep_at_most
  static uint32_t pool_index(uint32_t type, MemoryKind kind) {
    return 2 * type + (kind == MemoryKind::staging);
  }

  VkDevice device_;
  VkPhysicalDeviceMemoryProperties props_{};
  MemoryOptions options_;
  VkDeviceSize max_allocation_;
  VkDeviceSize atom_;
  VkDeviceSize min_alignment_;
  bool device_mapped_ = false;
  mutable std::mutex mutex_;
  std::vector<TypePool> pools_;
  MemoryStats stats_;
  uint64_t release_sequence_ = 0;
};

}  // namespace uniplane::vk
