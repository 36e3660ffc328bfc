#include "vk/logical_device.hpp"

#include <algorithm>
#include <cstring>
#include <vector>

#include "vk/check.hpp"

namespace cogstereo::vk {

bool hasDeviceExtension(VkPhysicalDevice physical, const char* name) {
  uint32_t count = 0;
  vkEnumerateDeviceExtensionProperties(physical, nullptr, &count, nullptr);
  std::vector<VkExtensionProperties> exts(count);
  vkEnumerateDeviceExtensionProperties(physical, nullptr, &count, exts.data());
  return std::any_of(exts.begin(), exts.end(), [&](const auto& e) { return std::strcmp(e.extensionName, name) == 0; });
}

VkDevice createLogicalDevice(VkPhysicalDevice physical, const DeviceInfo& info, uint32_t queueFamily) {
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qci.queueFamilyIndex = queueFamily;
  qci.queueCount = 1;
  qci.pQueuePriorities = &priority;
  std::vector<const char*> extensions;
  // The spec requires enabling it wherever it is offered (MoltenVK).
  if (hasDeviceExtension(physical, "VK_KHR_portability_subset")) extensions.push_back("VK_KHR_portability_subset");
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  dci.ppEnabledExtensionNames = extensions.data();
  // Features DeviceInfo reads from Vulkan 1.2 devices only, where their structs are core, enabled
  // where offered: fp16 arithmetic for shaders declaring Float16 (bench_fma16), timeline
  // semaphores for run()'s one submission per frame.
  VkPhysicalDeviceShaderFloat16Int8Features f16{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_FLOAT16_INT8_FEATURES};
  f16.shaderFloat16 = VK_TRUE;
  VkPhysicalDeviceTimelineSemaphoreFeatures timeline{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_TIMELINE_SEMAPHORE_FEATURES};
  timeline.timelineSemaphore = VK_TRUE;
  void* const timelineOrNone = info.timelineSemaphore ? &timeline : nullptr;
  f16.pNext = timelineOrNone;
  dci.pNext = info.shaderFloat16 ? static_cast<void*>(&f16) : timelineOrNone;
  VkDevice device = VK_NULL_HANDLE;
  VK_CHECK(vkCreateDevice(physical, &dci, nullptr, &device));
  return device;
}

}  // namespace cogstereo::vk
