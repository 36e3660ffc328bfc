#pragma once
// The logical device every Context opens (and the warm-up's helper devices, graph/compile_ahead.hpp):
// one compute queue and the features the runtime uses where the device offers them.
#include <vulkan/vulkan.h>

#include "cogstereo/context.hpp"

namespace cogstereo::vk {

bool hasDeviceExtension(VkPhysicalDevice physical, const char* name);
// One queue of queueFamily; fp16 arithmetic and timeline semaphores enabled where info says the
// device has them.
VkDevice createLogicalDevice(VkPhysicalDevice physical, const DeviceInfo& info, uint32_t queueFamily);

}  // namespace cogstereo::vk
