#include "vk/device_choice.hpp"

#include <algorithm>
#include <cctype>
#include <optional>
#include <tuple>

#include "cogstereo/error.hpp"

namespace cogstereo::vk {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string describeDevices(const std::vector<DeviceInfo>& devices) {
  std::string s;
  for (const auto& d : devices)
    s += (s.empty() ? "" : ", ") + std::to_string(d.index) + ": " + d.name + " (" + deviceTypeName(d.type) + ")";
  return s.empty() ? "none" : s;
}

int typeRank(DeviceType t) {
  switch (t) {
    case DeviceType::DiscreteGpu:
      return 0;
    case DeviceType::IntegratedGpu:
      return 1;
    case DeviceType::VirtualGpu:
      return 2;
    case DeviceType::Other:
      return 3;
    default:
      return 4;  // CPU last: a real GPU wins whenever there is one
  }
}

}  // namespace

size_t chooseDevice(const std::vector<DeviceInfo>& devices, const std::string& request) {
  if (devices.empty())
    throw Error(ErrorKind::Unsupported, "no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");
  if (request.empty()) {
    // Usable devices only, then by type (a GPU before a CPU driver), then by device-local memory
    // (the larger GPU), then by maxTexelBufferElements (more tensors take the texel path, which
    // is the faster one on CPU drivers: lavapipe before SwiftShader), then by index.
    std::optional<size_t> best;
    std::string unusable;
    for (size_t i = 0; i < devices.size(); ++i) {
      const DeviceInfo& d = devices[i];
      if (const std::string why = d.unmetRequirement(); !why.empty()) {
        unusable += "; " + std::to_string(d.index) + ": " + d.name + " " + why;
        continue;
      }
      const auto rank = [](const DeviceInfo& x) {
        return std::tuple(typeRank(x.type), -static_cast<double>(x.deviceLocalBytes),
                          -static_cast<double>(x.maxTexelBufferElements));
      };
      if (!best || rank(d) < rank(devices[*best])) best = i;
    }
    if (!best) throw Error(ErrorKind::Unsupported, "no usable Vulkan device" + unusable);
    return *best;
  }
  if (std::all_of(request.begin(), request.end(), [](unsigned char c) { return std::isdigit(c); })) {
    const unsigned long index = request.size() > 6 ? devices.size() : std::stoul(request);
    if (index >= devices.size())
      throw Error(ErrorKind::InvalidArgument,
                  "device index " + request + " is out of range; available devices: " + describeDevices(devices));
    return index;
  }
  for (size_t i = 0; i < devices.size(); ++i)
    if (lower(devices[i].name).find(lower(request)) != std::string::npos) return i;
  throw Error(ErrorKind::InvalidArgument,
              "no device matches '" + request + "'; available devices: " + describeDevices(devices));
}

}  // namespace cogstereo::vk
