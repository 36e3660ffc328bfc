#pragma once
// Checks every kernel plan makes before it dispatches: shaders index texels with 32-bit ints,
// and a dispatch may not exceed the device's workgroup counts. Errors name the node and limit.
#include <cstdint>
#include <string>

#include "cogstereo/context.hpp"

namespace cogstereo::ops {

void checkIndexRange(const std::string& node, const std::string& what, int64_t texels);
void checkGroups(const std::string& node, const uint32_t groups[3], const DeviceInfo& device);

}  // namespace cogstereo::ops
