#pragma once
// Which Vulkan device a Context opens: the one asked for, or the best usable one.
#include <string>
#include <vector>

#include "cogstereo/context.hpp"

namespace cogstereo::vk {

// request: "" (the best usable device), a decimal index, or a case-insensitive name substring.
// Throws cogstereo::Error naming the devices when none matches or none is usable.
size_t chooseDevice(const std::vector<DeviceInfo>& devices, const std::string& request);

}  // namespace cogstereo::vk
