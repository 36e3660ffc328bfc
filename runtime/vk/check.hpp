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
  throw Error(oom ? ErrorKind::OutOfMemory : ErrorKind::Vulkan, std::string(call) + " failed: " + resultName(r));
}

}  // namespace cogstereo::vk

#define VK_CHECK(call) ::cogstereo::vk::check((call), #call)
