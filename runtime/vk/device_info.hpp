#pragma once
#include <vulkan/vulkan.h>

#include <string>

#include "cogstereo/context.hpp"

namespace cogstereo::vk {

DeviceInfo readDeviceInfo(VkPhysicalDevice physical, uint32_t index);
// lavapipe (Mesa's llvmpipe): the driver whose LLVM back end never fuses a*b + c and whose thread
// count LP_NUM_THREADS sets.
inline bool isLavapipe(const DeviceInfo& d) { return d.driverId == VK_DRIVER_ID_MESA_LLVMPIPE; }
// "llvmpipe Mesa 22.3.6 (LLVM 15.0.6)": the driver's name and, where it gives one, its version text.
inline std::string driverDescription(const DeviceInfo& d) {
  return d.driverName + (d.driverInfo.empty() ? "" : " " + d.driverInfo);
}
// The queue family used for compute (a compute-capable family; -1 when there is none).
int computeQueueFamily(VkPhysicalDevice physical);

}  // namespace cogstereo::vk
