#include "engine/vk/pipeline_cache.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

#include "engine/vk/context.h"
#include "engine/vk/shader_override.h"
#include "engine/vk/shader_registry.h"
#include "engine/vk/vk_check.h"

namespace uniplane::vk {

SpecConstants& SpecConstants::set(uint32_t id, uint32_t v) {
  auto it = std::lower_bound(values_.begin(), values_.end(), id,
                             [](const auto& p, uint32_t i) { return p.first < i; });
  if (it != values_.end() && it->first == id)
    it->second = v;
  else
    values_.insert(it, {id, v});
  return *this;
}

SpecConstants& SpecConstants::set_float(uint32_t id, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  return set(id, bits);
}

std::string SpecConstants::key() const {
  std::string k;
  for (auto [id, v] : values_) k += std::to_string(id) + "=" + std::to_string(v) + ";";
  return k;
}

namespace {

std::string uuid_hex(const DeviceCaps& caps) {
  std::string s;
  char buf[3];
  for (uint8_t b : caps.pipeline_cache_uuid) {
    std::snprintf(buf, sizeof buf, "%02x", b);
    s += buf;
  }
  return s;
}

// Header of vkGetPipelineCacheData (VkPipelineCacheHeaderVersionOne): length, version, vendor, device, uuid.
bool header_matches(const std::vector<char>& data, const DeviceCaps& caps) {
  if (data.size() < 32) return false;
  uint32_t len, version, vendor, device;
  std::memcpy(&len, data.data(), 4);
  std::memcpy(&version, data.data() + 4, 4);
  std::memcpy(&vendor, data.data() + 8, 4);
  std::memcpy(&device, data.data() + 12, 4);
  return len >= 32 && version == VK_PIPELINE_CACHE_HEADER_VERSION_ONE && vendor == caps.vendor_id &&
         device == caps.device_id && std::memcmp(data.data() + 16, caps.pipeline_cache_uuid.data(), 16) == 0;
}

VkDescriptorType descriptor_type(DescriptorKind k) {
  switch (k) {
    case DescriptorKind::storage_buffer:
      return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    case DescriptorKind::uniform_buffer:
      return VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    case DescriptorKind::uniform_texel_buffer:
      return VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    case DescriptorKind::storage_texel_buffer:
      return VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
  }
  return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
}

}  // namespace

PipelineCache::PipelineCache(Context& ctx) : ctx_(ctx) {
  std::vector<char> initial;
  const std::string& dir = ctx.options().pipeline_cache_dir;
  if (!dir.empty()) {
    file_ = (std::filesystem::path(dir) / ("pipelines-" + uuid_hex(ctx.caps()) + ".bin")).string();
    std::ifstream in(file_, std::ios::binary);
    if (in) {
      initial.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      if (!header_matches(initial, ctx.caps())) {
        std::cerr << "uniplane: ignoring pipeline cache " << file_
                  << " (written for another device or driver)\n";
        initial.clear();
      }
    }
  }
  VkPipelineCacheCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
  ci.initialDataSize = initial.size();
  ci.pInitialData = initial.empty() ? nullptr : initial.data();
  VkResult r = vkCreatePipelineCache(ctx.device(), &ci, nullptr, &cache_);
  if (r != VK_SUCCESS && !initial.empty()) {  // corrupt file: start empty rather than fail
    ci.initialDataSize = 0;
    ci.pInitialData = nullptr;
    initial.clear();
    r = vkCreatePipelineCache(ctx.device(), &ci, nullptr, &cache_);
  }
  check(r, "vkCreatePipelineCache", "creating the pipeline cache");
  loaded_bytes_ = initial.size();
}

PipelineCache::~PipelineCache() {
  try {
    save();
  } catch (const std::exception& e) {
    std::cerr << "uniplane: could not save the pipeline cache: " << e.what() << "\n";
  }
  for (auto& [k, p] : pipelines_) {
    vkDestroyPipeline(ctx_.device(), p->pipeline, nullptr);
    vkDestroyPipelineLayout(ctx_.device(), p->layout, nullptr);
    vkDestroyDescriptorSetLayout(ctx_.device(), p->set_layout, nullptr);
  }
  for (auto& [k, m] : modules_) vkDestroyShaderModule(ctx_.device(), m.module, nullptr);
  vkDestroyPipelineCache(ctx_.device(), cache_, nullptr);
}

void PipelineCache::save() const {
  if (file_.empty()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  size_t size = 0;
  UP_VK(vkGetPipelineCacheData(ctx_.device(), cache_, &size, nullptr), "reading the pipeline cache");
  std::vector<char> data(size);
  UP_VK(vkGetPipelineCacheData(ctx_.device(), cache_, &size, data.data()), "reading the pipeline cache");
  data.resize(size);
  namespace fs = std::filesystem;
  fs::create_directories(fs::path(file_).parent_path());
  const std::string tmp = file_ + ".tmp" + std::to_string(reinterpret_cast<uintptr_t>(this));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(data.data(), std::streamsize(data.size()));
    if (!out) throw Error("writing the pipeline cache " + tmp + " failed");
  }
  fs::rename(tmp, file_);
}

std::vector<ShaderOverrideInfo> PipelineCache::shader_overrides() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return overrides_;
}

size_t PipelineCache::pipeline_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pipelines_.size();
}

const PipelineCache::Module& PipelineCache::module(std::string_view shader) {
  auto it = modules_.find(std::string(shader));
  if (it != modules_.end()) return it->second;
  const FoundShader found = find_shader_in(shader, ctx_.options().shader_registries);
  std::span<const uint32_t> words = found.words;
  Module m;
  m.iface = reflect_spirv(words, std::string(shader));
  std::optional<ShaderOverride> edited;
  if (!ctx_.options().shader_dir.empty())
    edited =
        load_shader_override(ctx_.options().shader_dir, shader, words, m.iface, found.registry->source_dir);
  if (edited) {
    overrides_.push_back({std::string(shader), edited->path, edited->spirv_hash, edited->same_as_embedded});
    words = edited->words;
    m.iface = edited->iface;
  }
  VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  ci.codeSize = words.size() * 4;
  ci.pCode = words.data();
  UP_VK(vkCreateShaderModule(ctx_.device(), &ci, nullptr, &m.module),
        "creating the shader module '" + std::string(shader) + "'");
  return modules_.emplace(std::string(shader), std::move(m)).first->second;
}

const Pipeline& PipelineCache::get(const PipelineRequest& req) {
  const std::string key = std::string(req.shader) + "|" + req.spec.key() + "|" +
                          std::to_string(req.required_subgroup_size) + (req.full_subgroups ? "F" : "");
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto it = pipelines_.find(key); it != pipelines_.end()) return *it->second;
  const auto t0 = std::chrono::steady_clock::now();
  const Module& mod = module(req.shader);
  const std::string what =
      "creating the pipeline for shader '" + std::string(req.shader) + "' [" + req.spec.key() + "]";
  auto p = std::make_unique<Pipeline>();
  p->name = std::string(req.shader);
  p->iface = mod.iface;

  std::vector<VkDescriptorSetLayoutBinding> lb;
  for (const BindingInfo& b : mod.iface.bindings) {
    VkDescriptorSetLayoutBinding x{};
    x.binding = b.binding;
    x.descriptorType = descriptor_type(b.kind);
    x.descriptorCount = 1;
    x.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    lb.push_back(x);
    p->descriptor_types.push_back(x.descriptorType);
  }
  VkDescriptorSetLayoutCreateInfo sci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  if (ctx_.push_descriptors()) sci.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
  sci.bindingCount = uint32_t(lb.size());
  sci.pBindings = lb.data();
  UP_VK(vkCreateDescriptorSetLayout(ctx_.device(), &sci, nullptr, &p->set_layout), what);

  VkPushConstantRange pcr{VK_SHADER_STAGE_COMPUTE_BIT, 0, mod.iface.push_constant_bytes};
  VkPipelineLayoutCreateInfo lci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  lci.setLayoutCount = 1;
  lci.pSetLayouts = &p->set_layout;
  lci.pushConstantRangeCount = pcr.size ? 1 : 0;
  lci.pPushConstantRanges = &pcr;
  if (pcr.size > ctx_.caps().max_push_constants)
    throw Error("shader '" + p->name + "' declares " + std::to_string(pcr.size) +
                " bytes of push constants; the device allows " +
                std::to_string(ctx_.caps().max_push_constants));
  VkResult r = vkCreatePipelineLayout(ctx_.device(), &lci, nullptr, &p->layout);
  if (r != VK_SUCCESS) {
    vkDestroyDescriptorSetLayout(ctx_.device(), p->set_layout, nullptr);
    check(r, "vkCreatePipelineLayout", what);
  }

  // Only constants the shader declares are passed; others are a wrapper bug.
  std::vector<VkSpecializationMapEntry> entries;
  std::vector<uint32_t> data;
  for (auto [id, v] : req.spec.values()) {
    const bool declared = std::any_of(mod.iface.spec_constants.begin(), mod.iface.spec_constants.end(),
                                      [&, id = id](const SpecInfo& s) { return s.id == id; });
    if (!declared) {
      vkDestroyPipelineLayout(ctx_.device(), p->layout, nullptr);
      vkDestroyDescriptorSetLayout(ctx_.device(), p->set_layout, nullptr);
      throw Error("shader '" + p->name + "' has no specialization constant with id " + std::to_string(id));
    }
    entries.push_back({id, uint32_t(data.size() * 4), 4});
    data.push_back(v);
  }
  p->local_size = mod.iface.local_size;
  for (int k = 0; k < 3; ++k) {
    const int sid = mod.iface.local_size_spec_id[k];
    if (sid < 0) continue;
    for (auto [id, v] : req.spec.values())
      if (int(id) == sid) p->local_size[k] = v;
  }
  VkSpecializationInfo si{uint32_t(entries.size()), entries.data(), data.size() * 4, data.data()};
  VkPipelineShaderStageRequiredSubgroupSizeCreateInfoEXT rss{
      VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_REQUIRED_SUBGROUP_SIZE_CREATE_INFO_EXT};
  VkComputePipelineCreateInfo pci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  pci.flags = VK_PIPELINE_CREATE_DISPATCH_BASE_BIT;  // the recorder splits large grids with vkCmdDispatchBase
  pci.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  pci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  pci.stage.module = mod.module;
  pci.stage.pName = "main";
  pci.stage.pSpecializationInfo = entries.empty() ? nullptr : &si;
  if (ctx_.caps().subgroup_size_control) {
    if (req.full_subgroups) pci.stage.flags |= VK_PIPELINE_SHADER_STAGE_CREATE_REQUIRE_FULL_SUBGROUPS_BIT_EXT;
    if (req.required_subgroup_size) {
      rss.requiredSubgroupSize = req.required_subgroup_size;
      pci.stage.pNext = &rss;
    }
  } else if (req.required_subgroup_size && req.required_subgroup_size != ctx_.caps().subgroup_size) {
    vkDestroyPipelineLayout(ctx_.device(), p->layout, nullptr);
    vkDestroyDescriptorSetLayout(ctx_.device(), p->set_layout, nullptr);
    throw Error(what + ": needs subgroup size " + std::to_string(req.required_subgroup_size) +
                " but the device has no subgroup size control");
  }
  pci.layout = p->layout;
  r = vkCreateComputePipelines(ctx_.device(), cache_, 1, &pci, nullptr, &p->pipeline);
  if (r != VK_SUCCESS) {
    vkDestroyPipelineLayout(ctx_.device(), p->layout, nullptr);
    vkDestroyDescriptorSetLayout(ctx_.device(), p->set_layout, nullptr);
    check(r, "vkCreateComputePipelines", what);
  }
  ctx_.name_object(VK_OBJECT_TYPE_PIPELINE, reinterpret_cast<uint64_t>(p->pipeline), p->name);
  compile_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return *pipelines_.emplace(key, std::move(p)).first->second;
}

}  // namespace uniplane::vk
