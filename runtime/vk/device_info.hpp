#pragma once
#include <vulkan/vulkan.h>

#include "cogstereo/context.hpp"

namespace cogstereo::vk {

DeviceInfo readDeviceInfo(VkPhysicalDevice physical, uint32_t index);
// The queue family used for compute (a compute-capable family; -1 when there is none).
int computeQueueFamily(VkPhysicalDevice physical);

}  // namespace cogstereo::vk
