#include "engine/vk/memory.h"

#include <algorithm>
#include <sstream>

#include "engine/vk/vk_check.h"

namespace uniplane::vk {

namespace {
VkDeviceSize align_up(VkDeviceSize v, VkDeviceSize a) {
  return (v + a - 1) / a * a;
}
std::string mib(VkDeviceSize b) {
  std::ostringstream o;
  o.precision(1);
  o << std::fixed << double(b) / (1 << 20) << " MiB";
  return o.str();
}
}  // namespace

MemoryAllocator::MemoryAllocator(VkDevice device, VkPhysicalDevice physical, const DeviceCaps& caps,
                                 const MemoryOptions& options)
    : device_(device), options_(options) {
  vkGetPhysicalDeviceMemoryProperties(physical, &props_);
  pools_.resize(
      2 * props_.memoryTypeCount);  // per (type, kind): staging blocks are mapped, device ones maybe not
  max_allocation_ =
      caps.max_memory_allocation_size ? caps.max_memory_allocation_size : (VkDeviceSize(1) << 30);
  atom_ = std::max<VkDeviceSize>(caps.non_coherent_atom_size, 1);
  // Every suballocation starts on an offset that satisfies descriptor and mapping alignment rules.
  min_alignment_ = std::max({caps.min_storage_buffer_offset_alignment, caps.min_texel_buffer_offset_alignment,
                             atom_, VkDeviceSize(16)});
  options_.block_size = std::min(options_.block_size, max_allocation_);
  device_mapped_ = caps.unified_memory && !options.force_staging;
}

MemoryAllocator::~MemoryAllocator() {
  for (auto& pool : pools_)
    for (auto& b : pool.blocks)
      if (b.memory != VK_NULL_HANDLE) {
        if (b.mapped) vkUnmapMemory(device_, b.memory);
        vkFreeMemory(device_, b.memory, nullptr);
      }
}

void MemoryAllocator::free_block(Block& b) {
  if (b.mapped) vkUnmapMemory(device_, b.memory);
  vkFreeMemory(device_, b.memory, nullptr);
  stats_.reserved_bytes -= b.size;
  --stats_.blocks;
  if (b.cached_at) {
    stats_.cached_bytes -= b.size;
    --stats_.cached_blocks;
    ++stats_.cache_evictions;
  }
  b = Block{};
}

void MemoryAllocator::evict_cached(VkDeviceSize keep_at_most) {
  while (stats_.cached_bytes > keep_at_most) {
    Block* oldest = nullptr;
    for (auto& pool : pools_)
      for (auto& b : pool.blocks)
        if (b.cached_at && (!oldest || b.cached_at < oldest->cached_at)) oldest = &b;
    if (!oldest) break;
    free_block(*oldest);
  }
}

void MemoryAllocator::trim_cache() {
  std::lock_guard<std::mutex> lock(mutex_);
  evict_cached(0);
}

VkDeviceMemory MemoryAllocator::allocate_memory(uint32_t type, VkDeviceSize size, const std::string& what) {
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = size;
  ai.memoryTypeIndex = type;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  const bool injected = ++stats_.block_requests == options_.fail_block_request;
  auto over_budget = [&] {
    return options_.budget_bytes && stats_.reserved_bytes + size > options_.budget_bytes;
  };
  auto try_allocate = [&] {
    return injected || over_budget() ? VK_ERROR_OUT_OF_DEVICE_MEMORY
                                     : vkAllocateMemory(device_, &ai, nullptr, &memory);
  };
  VkResult r = try_allocate();
  if ((r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY) && stats_.cached_bytes > 0) {
    evict_cached(0);  // memory pressure: the cached blocks go first
    r = try_allocate();
  }
  std::string context = "allocating a " + mib(size) + " block for " + what;
  if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY && injected)
    context += " (fault injected: MemoryOptions::fail_block_request = " +
               std::to_string(options_.fail_block_request) + ")";
  else if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY && over_budget())
    context += " (over MemoryOptions::budget_bytes: " + mib(stats_.reserved_bytes) + " of " +
               mib(options_.budget_bytes) + " held)";
  if (r != VK_SUCCESS) ++stats_.failed_block_requests;
  check(r, "vkAllocateMemory", context);
  return memory;
}

// The smallest cached block of this pool that holds `size` bytes within the slack; UINT32_MAX if none.
uint32_t MemoryAllocator::reuse_cached(uint32_t pool, VkDeviceSize size) {
  auto& blocks = pools_[pool].blocks;
  const VkDeviceSize most = size + size * options_.dedicated_reuse_slack_percent / 100;
  uint32_t best = UINT32_MAX;
  for (uint32_t i = 0; i < blocks.size(); ++i) {
    const Block& b = blocks[i];
    if (b.cached_at && b.size >= size && b.size <= most && (best == UINT32_MAX || b.size < blocks[best].size))
      best = i;
  }
  if (best != UINT32_MAX) {
    Block& b = blocks[best];
    b.cached_at = 0;
    stats_.cached_bytes -= b.size;
    --stats_.cached_blocks;
    ++stats_.dedicated_reuses;
  }
  return best;
}

uint32_t MemoryAllocator::choose_type(uint32_t type_bits, MemoryKind kind, const std::string& what) const {
  // Preference lists, best first; each entry is (required flags).
  std::vector<VkMemoryPropertyFlags> prefs;
  const VkMemoryPropertyFlags DL = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
  const VkMemoryPropertyFlags HV = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
  const VkMemoryPropertyFlags HC = VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  if (kind == MemoryKind::device) {
    if (device_mapped_) prefs = {DL | HV | HC, DL | HV};
    prefs.push_back(DL);
    prefs.push_back(0);
  } else {
    prefs = {HV | HC | VK_MEMORY_PROPERTY_HOST_CACHED_BIT, HV | HC, HV};
  }
  for (VkMemoryPropertyFlags want : prefs)
    for (uint32_t t = 0; t < props_.memoryTypeCount; ++t)
      if ((type_bits & (1u << t)) && (props_.memoryTypes[t].propertyFlags & want) == want) return t;
  throw Error("no Vulkan memory type fits " + what);
}

uint32_t MemoryAllocator::new_block(uint32_t type, MemoryKind kind, VkDeviceSize size, bool dedicated,
                                    const std::string& what) {
  Block b;
  b.size = size;
  b.dedicated = dedicated;
  b.memory = allocate_memory(type, size, what);
  if (dedicated) ++stats_.dedicated_allocations;
  const bool map = kind == MemoryKind::staging || device_mapped_;
  if (map && (props_.memoryTypes[type].propertyFlags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT)) {
    VkResult r = vkMapMemory(device_, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped);
    if (r != VK_SUCCESS) {
      vkFreeMemory(device_, b.memory, nullptr);
      check(r, "vkMapMemory", "mapping a " + mib(size) + " block for " + what);
    }
  }
  b.free.emplace(0, size);
  auto& blocks = pools_[pool_index(type, kind)].blocks;
  // Reuse an empty slot left by a released dedicated block.
  for (uint32_t i = 0; i < blocks.size(); ++i)
    if (blocks[i].memory == VK_NULL_HANDLE) {
      blocks[i] = std::move(b);
      ++stats_.blocks;
      stats_.reserved_bytes += size;
      stats_.peak_reserved_bytes = std::max(stats_.peak_reserved_bytes, stats_.reserved_bytes);
      return i;
    }
  blocks.push_back(std::move(b));
  ++stats_.blocks;
  stats_.reserved_bytes += size;
  stats_.peak_reserved_bytes = std::max(stats_.peak_reserved_bytes, stats_.reserved_bytes);
  return uint32_t(blocks.size() - 1);
}

Allocation MemoryAllocator::allocate(const VkMemoryRequirements& req, MemoryKind kind,
                                     const std::string& what) {
  if (req.size > max_allocation_)
    throw Error(what + " needs " + mib(req.size) + ", more than the device's maxMemoryAllocationSize (" +
                mib(max_allocation_) + ")");
  std::lock_guard<std::mutex> lock(mutex_);
  const uint32_t type = choose_type(req.memoryTypeBits, kind, what);
  const VkDeviceSize align = std::max(req.alignment, min_alignment_);
  const VkDeviceSize size = align_up(std::max<VkDeviceSize>(req.size, 1), atom_);
  auto& blocks = pools_[pool_index(type, kind)].blocks;

  auto take = [&](uint32_t bi) -> Allocation {
    Block& b = blocks[bi];
    for (auto it = b.free.begin(); it != b.free.end(); ++it) {
      const VkDeviceSize start = align_up(it->first, align);
      const VkDeviceSize end = it->first + it->second;
      if (start + size > end) continue;
      const VkDeviceSize free_off = it->first;
      b.free.erase(it);
      if (start > free_off) b.free.emplace(free_off, start - free_off);
      if (end > start + size) b.free.emplace(start + size, end - start - size);
      ++b.live;
      Allocation a;
      a.type_index = pool_index(type, kind);
      a.block = bi;
      a.offset = start;
      a.size = size;
      a.memory = b.memory;
      a.mapped = b.mapped ? static_cast<char*>(b.mapped) + start : nullptr;
      a.coherent = props_.memoryTypes[type].propertyFlags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      stats_.used_bytes += size;
      stats_.peak_used_bytes = std::max(stats_.peak_used_bytes, stats_.used_bytes);
      ++stats_.live_allocations;
      return a;
    }
    return {};
  };

  if (size <= options_.block_size / 2) {
    for (uint32_t bi = 0; bi < blocks.size(); ++bi)
      if (blocks[bi].memory != VK_NULL_HANDLE && !blocks[bi].dedicated) {
        Allocation a = take(bi);
        if (a.valid()) return a;
      }
    return take(new_block(type, kind, options_.block_size, false, what));
  }
  // Large resources get a block of their own: a cached one that fits, else a fresh one.
  const VkDeviceSize block_bytes = align_up(size, align);
  const uint32_t cached = reuse_cached(pool_index(type, kind), block_bytes);
  if (cached != UINT32_MAX) return take(cached);
  return take(new_block(type, kind, block_bytes, true, what));
}

void MemoryAllocator::release(const Allocation& a) {
  if (!a.valid()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  Block& b = pools_[a.type_index].blocks[a.block];
  auto [it, inserted] = b.free.emplace(a.offset, a.size);
  (void)inserted;
  // Coalesce with the next and previous free ranges.
  auto next = std::next(it);
  if (next != b.free.end() && it->first + it->second == next->first) {
    it->second += next->second;
    b.free.erase(next);
  }
  if (it != b.free.begin()) {
    auto prev = std::prev(it);
    if (prev->first + prev->second == it->first) {
      prev->second += it->second;
      b.free.erase(it);
    }
  }
  --b.live;
  stats_.used_bytes -= a.size;
  --stats_.live_allocations;
  if (b.dedicated && b.live == 0) {
    if (b.size > options_.dedicated_cache_bytes) {
      free_block(b);
      return;
    }
    b.cached_at = ++release_sequence_;
    stats_.cached_bytes += b.size;
    ++stats_.cached_blocks;
    evict_cached(options_.dedicated_cache_bytes);
  }
}

void MemoryAllocator::reset_peaks() {
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.peak_used_bytes = stats_.used_bytes;
  stats_.peak_reserved_bytes = stats_.reserved_bytes;
}

MemoryStats MemoryAllocator::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

}  // namespace uniplane::vk
