#include "ops/dispatch_limits.hpp"

#include "cogstereo/error.hpp"

namespace cogstereo::ops {

void checkIndexRange(const std::string& node, const std::string& what, int64_t texels) {
  if (texels > INT32_MAX)
    throw Error(ErrorKind::Unsupported, node + ": the " + what + " has " + std::to_string(texels) +
                                            " texels; kernels index with 32 bits (at most 2^31 - 1)");
}

void checkGroups(const std::string& node, const uint32_t groups[3], const DeviceInfo& device) {
  for (int i = 0; i < 3; ++i)
    if (groups[i] > device.maxComputeWorkGroupCount[i])
      throw Error(ErrorKind::Unsupported, node + ": needs " + std::to_string(groups[i]) + " workgroups along axis " +
                                              std::to_string(i) + " but the device allows " +
                                              std::to_string(device.maxComputeWorkGroupCount[i]));
}

}  // namespace cogstereo::ops
