#pragma once
// Turns a failing VkResult into a cogstereo::Error that names the call and the result.
#include <vulkan/vulkan.h>

#include <string>

#include "cogstereo/error.hpp"

namespace cogstereo::vk {

const char* resultName(VkResult r);

inline void check(VkResult r, const char* call) {
  if (r == VK_SUCCESS) return;
  const bool oom = r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY;
  if (r == VK_ERROR_DEVICE_LOST)
    throw Error(ErrorKind::DeviceLost, std::string(call) +
                                           " failed: VK_ERROR_DEVICE_LOST (the driver gave the device up after a fault "
                                           "or a hang): make a new Context to go on");
  throw Error(oom ? ErrorKind::OutOfMemory : ErrorKind::Vulkan, std::string(call) + " failed: " + resultName(r));
}

}  // namespace cogstereo::vk

#define VK_CHECK(call) ::cogstereo::vk::check((call), #call)
