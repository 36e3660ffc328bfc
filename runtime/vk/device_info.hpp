#pragma once
#include <vulkan/vulkan.h>

#include <string>

#include "cogstereo/context.hpp"

namespace cogstereo::vk {

DeviceInfo readDeviceInfo(VkPhysicalDevice physical, uint32_t index);
// lavapipe (Mesa's llvmpipe): the driver whose LLVM back end never fuses a*b + c and whose thread
// count LP_NUM_THREADS sets.
inline bool isLavapipe(const DeviceInfo& d) { return d.driverId == VK_DRIVER_ID_MESA_LLVMPIPE; }
// Whether the driver compiles a pipeline's code at its first dispatch instead of in
// vkCreateComputePipelines: lavapipe does (its LLVM JIT runs on the queue's thread). SwiftShader
// compiles at creation (docs/lavapipe.md §7 has both measured), as GPU drivers do.
inline bool compilesAtFirstDispatch(const DeviceInfo& d) { return isLavapipe(d); }
// "llvmpipe Mesa 22.3.6 (LLVM 15.0.6)": the driver's name and, where it gives one, its version text.
inline std::string driverDescription(const DeviceInfo& d) {
  return d.driverName + (d.driverInfo.empty() ? "" : " " + d.driverInfo);
}
// The queue family used for compute (a compute-capable family; -1 when there is none).
int computeQueueFamily(VkPhysicalDevice physical);

}  // namespace cogstereo::vk
