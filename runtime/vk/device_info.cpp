#include "vk/device_info.hpp"

#include <cstring>
#include <string>
#include <vector>

namespace cogstereo::vk {

const char* resultName(VkResult r) {
  switch (r) {
#define CASE(x) \
  case x: \
    return #x;
    CASE(VK_SUCCESS)
    CASE(VK_NOT_READY)
    CASE(VK_TIMEOUT)
    CASE(VK_INCOMPLETE)
    CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    CASE(VK_ERROR_INITIALIZATION_FAILED)
    CASE(VK_ERROR_DEVICE_LOST)
    CASE(VK_ERROR_MEMORY_MAP_FAILED)
    CASE(VK_ERROR_LAYER_NOT_PRESENT)
    CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    CASE(VK_ERROR_TOO_MANY_OBJECTS)
    CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    CASE(VK_ERROR_FRAGMENTED_POOL)
    CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    CASE(VK_ERROR_INVALID_SHADER_NV)
#undef CASE
    default:
      return "unknown VkResult";
  }
}

int computeQueueFamily(VkPhysicalDevice physical) {
  uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, families.data());
  // Prefer a compute family with timestamps; any compute family otherwise.
  int any = -1;
  for (uint32_t i = 0; i < count; ++i) {
    if (!(families[i].queueFlags & VK_QUEUE_COMPUTE_BIT)) continue;
    if (families[i].timestampValidBits > 0) return static_cast<int>(i);
    if (any < 0) any = static_cast<int>(i);
  }
  return any;
}

static DeviceType toDeviceType(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return DeviceType::DiscreteGpu;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return DeviceType::IntegratedGpu;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return DeviceType::VirtualGpu;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return DeviceType::Cpu;
    default:
      return DeviceType::Other;
  }
}

DeviceInfo readDeviceInfo(VkPhysicalDevice physical, uint32_t index) {
  DeviceInfo info;
  info.index = index;

  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceMaintenance3Properties maint3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
  VkPhysicalDeviceProperties basic{};
  vkGetPhysicalDeviceProperties(physical, &basic);
  // Driver properties, float16 and timeline-semaphore features are core in 1.2; chaining them on a 1.1 device
  // would be an invalid pNext chain.
  const bool vulkan12 = basic.apiVersion >= VK_API_VERSION_1_2;
  subgroup.pNext = &maint3;
  if (vulkan12) maint3.pNext = &driver;
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props.pNext = &subgroup;
  vkGetPhysicalDeviceProperties2(physical, &props);
  const VkPhysicalDeviceProperties& p = props.properties;
  const VkPhysicalDeviceLimits& l = p.limits;

  info.name = p.deviceName;
  info.type = toDeviceType(p.deviceType);
  info.vendorId = p.vendorID;
  info.deviceId = p.deviceID;
  info.apiVersion = p.apiVersion;
  info.driverVersion = p.driverVersion;
  std::memcpy(info.pipelineCacheUuid, p.pipelineCacheUUID, sizeof(info.pipelineCacheUuid));
  if (vulkan12) {
    info.driverId = driver.driverID;
    info.driverName = driver.driverName;
    info.driverInfo = driver.driverInfo;
  }

  info.maxStorageBufferRange = l.maxStorageBufferRange;
  info.maxTexelBufferElements = l.maxTexelBufferElements;
  info.maxMemoryAllocationSize = maint3.maxMemoryAllocationSize;
  info.minStorageBufferOffsetAlignment = l.minStorageBufferOffsetAlignment;
  info.minTexelBufferOffsetAlignment = l.minTexelBufferOffsetAlignment;
  info.maxComputeSharedMemorySize = l.maxComputeSharedMemorySize;
  info.maxComputeWorkGroupInvocations = l.maxComputeWorkGroupInvocations;
  for (int i = 0; i < 3; ++i) {
    info.maxComputeWorkGroupCount[i] = l.maxComputeWorkGroupCount[i];
    info.maxComputeWorkGroupSize[i] = l.maxComputeWorkGroupSize[i];
  }
  info.maxPushConstantsSize = l.maxPushConstantsSize;
  constexpr uint32_t kArm = 0x13B5, kQualcomm = 0x5143, kImagination = 0x1010;
  info.smallRegisterFile = p.vendorID == kArm || p.vendorID == kQualcomm || p.vendorID == kImagination;
  info.timestampPeriodNs = l.timestampPeriod;

  info.subgroupSize = subgroup.subgroupSize;
  const bool computeStage = subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT;
  info.subgroupBasic = computeStage && (subgroup.supportedOperations & VK_SUBGROUP_FEATURE_BASIC_BIT);
  info.subgroupBallot = computeStage && (subgroup.supportedOperations & VK_SUBGROUP_FEATURE_BALLOT_BIT);
  info.subgroupShuffle = computeStage && (subgroup.supportedOperations & VK_SUBGROUP_FEATURE_SHUFFLE_BIT);
  info.subgroupArithmetic = computeStage && (subgroup.supportedOperations & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT);

  VkPhysicalDevice16BitStorageFeatures storage16{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_16BIT_STORAGE_FEATURES};
  VkPhysicalDeviceShaderFloat16Int8Features f16{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_FLOAT16_INT8_FEATURES};
  VkPhysicalDeviceTimelineSemaphoreFeatures timeline{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_TIMELINE_SEMAPHORE_FEATURES};
  if (vulkan12) {
    storage16.pNext = &f16;
    f16.pNext = &timeline;
  }
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  features.pNext = &storage16;
  vkGetPhysicalDeviceFeatures2(physical, &features);
  info.storageBuffer16BitAccess = storage16.storageBuffer16BitAccess;
  info.shaderFloat16 = f16.shaderFloat16;
  info.timelineSemaphore = timeline.timelineSemaphore;

  VkFormatProperties fmt{};
  vkGetPhysicalDeviceFormatProperties(physical, VK_FORMAT_R32G32B32A32_SFLOAT, &fmt);
  info.rgba32fUniformTexelBuffer = fmt.bufferFeatures & VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT;
  vkGetPhysicalDeviceFormatProperties(physical, VK_FORMAT_R16G16B16A16_SFLOAT, &fmt);
  info.rgba16fUniformTexelBuffer = fmt.bufferFeatures & VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT;

  const int family = computeQueueFamily(physical);
  info.computeQueue = family >= 0;
  if (family >= 0) {
    uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, families.data());
    info.timestamps = families[family].timestampValidBits > 0 && l.timestampPeriod > 0.0f;
  }

  VkPhysicalDeviceMemoryProperties mem{};
  vkGetPhysicalDeviceMemoryProperties(physical, &mem);
  for (uint32_t i = 0; i < mem.memoryHeapCount; ++i) {
    if (mem.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT && mem.memoryHeaps[i].size > info.deviceLocalBytes)
      info.deviceLocalBytes = mem.memoryHeaps[i].size;
  }
  return info;
}

}  // namespace cogstereo::vk

namespace cogstereo {

std::string DeviceInfo::unmetRequirement() const {
  if (VK_API_VERSION_MAJOR(apiVersion) == 1 && VK_API_VERSION_MINOR(apiVersion) < 1)
    return "supports Vulkan 1." + std::to_string(VK_API_VERSION_MINOR(apiVersion)) + " only; CogStereo-VK needs 1.1";
  if (!computeQueue) return "has no compute queue";
  if (!rgba32fUniformTexelBuffer)
    return "cannot read R32G32B32A32_SFLOAT uniform texel buffers, which every kernel uses";
  return "";
}

}  // namespace cogstereo
