#pragma once
// Device profiles: the limits of a class of GPU applied over the real device's, so that the
// planners take that class's branches on any driver. lavapipe under the mobile profile plans
// GPU tiles, attention blocks and shared-memory tiling within mobile limits (65536 texels,
// 16 KiB shared memory, 128 invocations), which no CPU driver would select on its own, and
// places every tensor at the 256-byte offsets such a GPU requires (the allocator's ranges are
// 256-aligned on every device for this reason).
#include <optional>
#include <string>

#include "cogstereo/context.hpp"
#include "cogstereo/executor.hpp"

namespace cogstereo::vk {

// The device the planners see: the real one with the profile's type, each limit the smaller of
// the two (a profile never claims more than the driver allows) and each offset alignment the
// larger.
DeviceInfo profiledDevice(const DeviceInfo& real, DeviceProfile profile);

// "desktop" or "mobile" (COGSTEREO_DEVICE_PROFILE); throws cogstereo::Error for another name.
DeviceProfile parseDeviceProfile(const std::string& name);

// The options' profile, else COGSTEREO_DEVICE_PROFILE, else none.
DeviceProfile effectiveProfile(const std::optional<DeviceProfile>& requested);

}  // namespace cogstereo::vk
