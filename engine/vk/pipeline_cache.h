// Compute pipelines, created lazily on first use and cached by (shader, specialization constants,
// subgroup requirements). The driver's VkPipelineCache is kept on disk per device (keyed by its
// pipelineCacheUUID) so a second run skips shader compilation.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "engine/vk/spirv_reflect.h"

namespace uniplane::vk {

class Context;

// A shader the context took from ContextOptions::shader_dir instead of the embedded SPIR-V.
struct ShaderOverrideInfo {
  std::string name, path;
  uint64_t spirv_hash = 0;
  bool same_as_embedded = false;
};

// Specialization-constant values by constant_id, stored as raw 32-bit words.
class SpecConstants {
 public:
  SpecConstants& set(uint32_t id, uint32_t v);
  SpecConstants& set_int(uint32_t id, int32_t v) { return set(id, static_cast<uint32_t>(v)); }
  SpecConstants& set_float(uint32_t id, float v);
  SpecConstants& set_bool(uint32_t id, bool v) { return set(id, v ? 1u : 0u); }
  const std::vector<std::pair<uint32_t, uint32_t>>& values() const { return values_; }
  std::string key() const;

 private:
  std::vector<std::pair<uint32_t, uint32_t>> values_;  // sorted by id
};

struct PipelineRequest {
  std::string_view shader;
  SpecConstants spec;
  uint32_t required_subgroup_size = 0;  // VK_EXT_subgroup_size_control; 0: driver's choice
  bool full_subgroups = false;          // every subgroup of a workgroup is full
};

struct Pipeline {
  std::string name;  // shader name
  ShaderInterface iface;
  std::vector<VkDescriptorType> descriptor_types;  // per entry of iface.bindings
  std::array<uint32_t, 3> local_size{1, 1, 1};     // after specialization
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
};

class PipelineCache {
 public:
  explicit PipelineCache(Context& ctx);
  ~PipelineCache();  // saves the VkPipelineCache when a cache directory is set
  PipelineCache(const PipelineCache&) = delete;
  PipelineCache& operator=(const PipelineCache&) = delete;

  const Pipeline& get(const PipelineRequest& request);
  const Pipeline& get(std::string_view shader, const SpecConstants& spec = {}) {
    return get(PipelineRequest{shader, spec});
  }

  // Atomic write (temp file + rename) of the driver's cache data; no-op without a cache directory.
  void save() const;
  std::string cache_file() const { return file_; }
  bool loaded_from_disk() const { return loaded_bytes_ > 0; }
  size_t loaded_bytes() const { return loaded_bytes_; }
  size_t pipeline_count() const;
  double compile_seconds() const { return compile_seconds_; }
  // The shaders loaded so far from ContextOptions::shader_dir, in load order.
  std::vector<ShaderOverrideInfo> shader_overrides() const;

 private:
  struct Module {
    VkShaderModule module = VK_NULL_HANDLE;
    ShaderInterface iface;
  };
  const Module& module(std::string_view shader);

  Context& ctx_;
  VkPipelineCache cache_ = VK_NULL_HANDLE;
  std::string file_;
  size_t loaded_bytes_ = 0;
  double compile_seconds_ = 0;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, Module> modules_;
  std::unordered_map<std::string, std::unique_ptr<Pipeline>> pipelines_;
  std::vector<ShaderOverrideInfo> overrides_;
};

}  // namespace uniplane::vk
