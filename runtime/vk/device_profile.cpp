#include "vk/device_profile.hpp"

#include <algorithm>
#include <cstdlib>

#include "cogstereo/error.hpp"

namespace cogstereo::vk {

namespace {

struct ProfileLimits {
  DeviceType type;
  uint64_t texelElements, storageRange, allocation;
  uint32_t sharedMemory, invocations, groupsPerDimension;
  uint64_t offsetAlignment;  // a floor where the other limits are ceilings
};

// desktop: a discrete GPU of this decade (NVIDIA's and AMD's common limits, Intel's 64-byte
// alignment); mobile: the Vulkan minimums most phone GPUs report, and the largest offset
// alignment Vulkan allows (Mali and Adreno drivers have reported 256 bytes).
ProfileLimits limitsOf(DeviceProfile p) {
  if (p == DeviceProfile::Desktop)
    return {DeviceType::DiscreteGpu, 1u << 27, 4ull << 30, 4ull << 30, 48 << 10, 1024, 65535, 64};
  return {DeviceType::IntegratedGpu, 65536, 128ull << 20, 1ull << 30, 16 << 10, 128, 65535, 256};
}

}  // namespace

DeviceInfo profiledDevice(const DeviceInfo& real, DeviceProfile profile) {
  if (profile == DeviceProfile::None) return real;
  const ProfileLimits l = limitsOf(profile);
  DeviceInfo d = real;
  d.type = l.type;
  d.maxTexelBufferElements = std::min(d.maxTexelBufferElements, l.texelElements);
  d.maxStorageBufferRange = std::min(d.maxStorageBufferRange, l.storageRange);
  d.maxMemoryAllocationSize = std::min(d.maxMemoryAllocationSize, l.allocation);
  d.maxComputeSharedMemorySize = std::min(d.maxComputeSharedMemorySize, l.sharedMemory);
  d.maxComputeWorkGroupInvocations = std::min(d.maxComputeWorkGroupInvocations, l.invocations);
  for (uint32_t& n : d.maxComputeWorkGroupCount) n = std::min(n, l.groupsPerDimension);
  for (uint32_t& n : d.maxComputeWorkGroupSize) n = std::min(n, l.invocations);
  d.minStorageBufferOffsetAlignment = std::max(d.minStorageBufferOffsetAlignment, l.offsetAlignment);
  d.minTexelBufferOffsetAlignment = std::max(d.minTexelBufferOffsetAlignment, l.offsetAlignment);
  // Many phones run Vulkan 1.1 drivers without timeline semaphores (Android's 2022 baseline
  // asks for 1.1 only): under the mobile profile run() takes its fence path, and the GEMMs
  // plan for a phone's register file.
  if (profile == DeviceProfile::Mobile) {
    d.timelineSemaphore = false;
    d.smallRegisterFile = true;
  }
  return d;
}

DeviceProfile parseDeviceProfile(const std::string& name) {
  if (name == "desktop") return DeviceProfile::Desktop;
  if (name == "mobile") return DeviceProfile::Mobile;
  if (name.empty() || name == "none") return DeviceProfile::None;
  throw Error(ErrorKind::InvalidArgument, "device profile '" + name + "' is not one of: desktop, mobile, none");
}

DeviceProfile effectiveProfile(const std::optional<DeviceProfile>& requested) {
  if (requested) return *requested;
  const char* env = std::getenv("COGSTEREO_DEVICE_PROFILE");
  return env ? parseDeviceProfile(env) : DeviceProfile::None;
}

}  // namespace cogstereo::vk
