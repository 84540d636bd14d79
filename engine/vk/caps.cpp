#include "engine/vk/caps.h"

#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/vk/vk_check.h"

namespace uniplane::vk {

const char* device_class_name(DeviceClass c) {
  switch (c) {
    case DeviceClass::discrete_gpu:
      return "discrete GPU";
    case DeviceClass::integrated_gpu:
      return "integrated GPU";
    case DeviceClass::virtual_gpu:
      return "virtual GPU";
    case DeviceClass::cpu:
      return "CPU";
    default:
      return "other";
  }
}

namespace {

bool has_extension(const std::vector<VkExtensionProperties>& exts, const char* name) {
  for (const auto& e : exts)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

DeviceClass to_class(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return DeviceClass::discrete_gpu;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return DeviceClass::integrated_gpu;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return DeviceClass::virtual_gpu;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return DeviceClass::cpu;
    default:
      return DeviceClass::other;
  }
}

}  // namespace

DeviceCaps query_supported_caps(VkPhysicalDevice physical, uint32_t queue_family) {
  DeviceCaps c;
  uint32_t n_ext = 0;
  UP_VK(vkEnumerateDeviceExtensionProperties(physical, nullptr, &n_ext, nullptr),
        "listing device extensions");
  std::vector<VkExtensionProperties> exts(n_ext);
  UP_VK(vkEnumerateDeviceExtensionProperties(physical, nullptr, &n_ext, exts.data()),
        "listing device extensions");
  const bool ext_atomic_float = has_extension(exts, VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME);
  const bool ext_sg_control = has_extension(exts, VK_EXT_SUBGROUP_SIZE_CONTROL_EXTENSION_NAME);

  VkPhysicalDeviceSubgroupSizeControlPropertiesEXT sg_ctrl_props{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_SIZE_CONTROL_PROPERTIES_EXT};
  VkPhysicalDeviceVulkan12Properties p12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_PROPERTIES};
  VkPhysicalDeviceVulkan11Properties p11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_PROPERTIES};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props.pNext = &p11;
  p11.pNext = &p12;
  if (ext_sg_control) p12.pNext = &sg_ctrl_props;
  vkGetPhysicalDeviceProperties2(physical, &props);

  VkPhysicalDeviceShaderAtomicFloatFeaturesEXT f_atomic{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_FEATURES_EXT};
  VkPhysicalDeviceSubgroupSizeControlFeaturesEXT f_sg_ctrl{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_SIZE_CONTROL_FEATURES_EXT};
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  VkPhysicalDeviceVulkan11Features f11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES};
  VkPhysicalDeviceFeatures2 feats{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  feats.pNext = &f11;
  f11.pNext = &f12;
  void** tail = &f12.pNext;
  if (ext_atomic_float) {
    *tail = &f_atomic;
    tail = &f_atomic.pNext;
  }
  if (ext_sg_control) {
    *tail = &f_sg_ctrl;
    tail = &f_sg_ctrl.pNext;
  }
  vkGetPhysicalDeviceFeatures2(physical, &feats);

  const VkPhysicalDeviceLimits& L = props.properties.limits;
  c.name = props.properties.deviceName;
  c.driver_name = p12.driverName;
  c.driver_info = p12.driverInfo;
  c.driver_id = p12.driverID;
  c.device_class = to_class(props.properties.deviceType);
  c.vendor_id = props.properties.vendorID;
  c.device_id = props.properties.deviceID;
  c.api_version = props.properties.apiVersion;
  c.driver_version = props.properties.driverVersion;
  std::memcpy(c.pipeline_cache_uuid.data(), props.properties.pipelineCacheUUID, VK_UUID_SIZE);

  c.subgroup_size = p11.subgroupSize;
  c.min_subgroup_size = ext_sg_control ? sg_ctrl_props.minSubgroupSize : p11.subgroupSize;
  c.max_subgroup_size = ext_sg_control ? sg_ctrl_props.maxSubgroupSize : p11.subgroupSize;
  const bool compute_ops = (p11.subgroupSupportedStages & VK_SHADER_STAGE_COMPUTE_BIT) != 0;
  const VkSubgroupFeatureFlags ops = compute_ops ? p11.subgroupSupportedOperations : 0;
  c.subgroup_basic = ops & VK_SUBGROUP_FEATURE_BASIC_BIT;
  c.subgroup_vote = ops & VK_SUBGROUP_FEATURE_VOTE_BIT;
  c.subgroup_arithmetic = ops & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT;
  c.subgroup_ballot = ops & VK_SUBGROUP_FEATURE_BALLOT_BIT;
  c.subgroup_shuffle = ops & VK_SUBGROUP_FEATURE_SHUFFLE_BIT;
  c.subgroup_shuffle_relative = ops & VK_SUBGROUP_FEATURE_SHUFFLE_RELATIVE_BIT;
  c.subgroup_clustered = ops & VK_SUBGROUP_FEATURE_CLUSTERED_BIT;
  c.subgroup_quad = ops & VK_SUBGROUP_FEATURE_QUAD_BIT;
  c.subgroup_size_control = ext_sg_control && f_sg_ctrl.subgroupSizeControl && f_sg_ctrl.computeFullSubgroups;

  c.max_shared_memory = L.maxComputeSharedMemorySize;
  c.max_workgroup_invocations = L.maxComputeWorkGroupInvocations;
  for (int i = 0; i < 3; ++i) {
    c.max_workgroup_size[i] = L.maxComputeWorkGroupSize[i];
    c.max_workgroup_count[i] = L.maxComputeWorkGroupCount[i];
  }
  c.max_storage_buffer_range = L.maxStorageBufferRange;
  c.max_texel_buffer_elements = L.maxTexelBufferElements;
  c.max_push_constants = L.maxPushConstantsSize;
  c.max_bound_storage_buffers = L.maxPerStageDescriptorStorageBuffers;
  c.min_storage_buffer_offset_alignment = L.minStorageBufferOffsetAlignment;
  c.min_texel_buffer_offset_alignment = L.minTexelBufferOffsetAlignment;
  c.non_coherent_atom_size = L.nonCoherentAtomSize;
  c.max_memory_allocation_size = p11.maxMemoryAllocationSize;

  VkPhysicalDeviceMemoryProperties mem{};
  vkGetPhysicalDeviceMemoryProperties(physical, &mem);
  for (uint32_t h = 0; h < mem.memoryHeapCount; ++h)
    if (mem.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      c.device_local_heap_bytes = std::max<uint64_t>(c.device_local_heap_bytes, mem.memoryHeaps[h].size);
  for (uint32_t t = 0; t < mem.memoryTypeCount; ++t) {
    const auto f = mem.memoryTypes[t].propertyFlags;
    const bool both = (f & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT) && (f & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT);
    if (both && mem.memoryHeaps[mem.memoryTypes[t].heapIndex].size >= c.device_local_heap_bytes)
      c.unified_memory = true;
  }

  c.float16_arithmetic = f12.shaderFloat16;
  c.storage_buffer_16bit = f11.storageBuffer16BitAccess;
  c.float32_atomic_add = ext_atomic_float && f_atomic.shaderBufferFloat32AtomicAdd;
  c.timeline_semaphore = f12.timelineSemaphore;
  c.host_query_reset = f12.hostQueryReset;
  c.push_descriptor = has_extension(exts, VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME);

  uint32_t n_fam = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &n_fam, nullptr);
  std::vector<VkQueueFamilyProperties> fams(n_fam);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &n_fam, fams.data());
  if (queue_family < n_fam) c.timestamp_valid_bits = fams[queue_family].timestampValidBits;
  c.timestamps = c.timestamp_valid_bits > 0 && L.timestampPeriod > 0.0f;
  c.timestamp_period_ns = L.timestampPeriod;
  return c;
}

std::string describe_caps(const DeviceCaps& c) {
  std::ostringstream o;
  auto yes = [](bool b) { return b ? "yes" : "no"; };
  o << c.name << " (" << device_class_name(c.device_class) << ", driver " << c.driver_name << " "
    << c.driver_info << ", Vulkan " << VK_API_VERSION_MAJOR(c.api_version) << "."
    << VK_API_VERSION_MINOR(c.api_version) << "." << VK_API_VERSION_PATCH(c.api_version) << ")\n";
  o << "  subgroup size " << c.subgroup_size << " (" << c.min_subgroup_size << ".." << c.max_subgroup_size
    << "), size control " << yes(c.subgroup_size_control) << "; ops: basic " << yes(c.subgroup_basic)
    << ", vote " << yes(c.subgroup_vote) << ", arithmetic " << yes(c.subgroup_arithmetic) << ", ballot "
    << yes(c.subgroup_ballot) << ", shuffle " << yes(c.subgroup_shuffle) << ", shuffle-relative "
    << yes(c.subgroup_shuffle_relative) << ", clustered " << yes(c.subgroup_clustered) << ", quad "
    << yes(c.subgroup_quad) << "\n";
  o << "  shared memory " << c.max_shared_memory << " B, workgroup <= " << c.max_workgroup_invocations
    << " invocations (" << c.max_workgroup_size[0] << "x" << c.max_workgroup_size[1] << "x"
    << c.max_workgroup_size[2] << "), workgroup count <= " << c.max_workgroup_count[0] << "x"
    << c.max_workgroup_count[1] << "x" << c.max_workgroup_count[2] << "\n";
  o << "  maxStorageBufferRange " << c.max_storage_buffer_range << " B, maxTexelBufferElements "
    << c.max_texel_buffer_elements << ", push constants " << c.max_push_constants << " B, max allocation "
    << c.max_memory_allocation_size << " B, device-local heap " << c.device_local_heap_bytes
    << " B, unified memory " << yes(c.unified_memory) << "\n";
  o << "  fp16 arithmetic " << yes(c.float16_arithmetic) << ", 16-bit storage " << yes(c.storage_buffer_16bit)
    << ", fp32 atomic add " << yes(c.float32_atomic_add) << ", push descriptors " << yes(c.push_descriptor)
    << ", timeline semaphores " << yes(c.timeline_semaphore) << "\n";
  o << "  timestamps " << yes(c.timestamps) << " (" << c.timestamp_valid_bits << " bits, period "
    << c.timestamp_period_ns << " ns)\n";
  return o.str();
}

void to_json(nlohmann::json& j, const DeviceCaps& c) {
  char uuid[2 * VK_UUID_SIZE + 1];
  for (unsigned i = 0; i < VK_UUID_SIZE; ++i)
    std::snprintf(uuid + 2 * i, 3, "%02x", c.pipeline_cache_uuid[i]);
  j = nlohmann::json{{"name", c.name},
                     {"class", device_class_name(c.device_class)},
                     {"driver", c.driver_name + " " + c.driver_info},
                     {"vendor_id", c.vendor_id},
                     {"device_id", c.device_id},
                     {"pipeline_cache_uuid", uuid},
                     {"subgroup_size", c.subgroup_size},
                     {"subgroup_size_range", {c.min_subgroup_size, c.max_subgroup_size}},
                     {"subgroup_ops",
                      {{"basic", c.subgroup_basic},
                       {"vote", c.subgroup_vote},
                       {"arithmetic", c.subgroup_arithmetic},
                       {"ballot", c.subgroup_ballot},
                       {"shuffle", c.subgroup_shuffle},
                       {"shuffle_relative", c.subgroup_shuffle_relative},
                       {"clustered", c.subgroup_clustered},
                       {"quad", c.subgroup_quad}}},
                     {"subgroup_size_control", c.subgroup_size_control},
                     {"max_shared_memory", c.max_shared_memory},
                     {"max_workgroup_invocations", c.max_workgroup_invocations},
                     {"max_workgroup_size", c.max_workgroup_size},
                     {"max_workgroup_count", c.max_workgroup_count},
                     {"max_storage_buffer_range", c.max_storage_buffer_range},
                     {"max_texel_buffer_elements", c.max_texel_buffer_elements},
                     {"max_push_constants", c.max_push_constants},
                     {"max_memory_allocation_size", c.max_memory_allocation_size},
                     {"device_local_heap_bytes", c.device_local_heap_bytes},
                     {"unified_memory", c.unified_memory},
                     {"float16_arithmetic", c.float16_arithmetic},
                     {"storage_buffer_16bit", c.storage_buffer_16bit},
                     {"float32_atomic_add", c.float32_atomic_add},
                     {"push_descriptor", c.push_descriptor},
                     {"timeline_semaphore", c.timeline_semaphore},
                     {"timestamps", c.timestamps},
                     {"timestamp_period_ns", c.timestamp_period_ns}};
}

}  // namespace uniplane::vk
