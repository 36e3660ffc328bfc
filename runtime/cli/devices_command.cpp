// cogstereo devices: every Vulkan device with the limits and features the runtime reads, and
// the one a command would open.
#include <cstdio>
#include <cstdlib>

#include "cli/commands.hpp"
#include "cogstereo/error.hpp"
#include "vk/device_choice.hpp"
#include "vk/shader_registry.hpp"
#include "vk/size_text.hpp"

namespace cogstereo::cli {

namespace {
using vk::sizeText;

void printDevice(const DeviceInfo& d) {
  std::printf("%u: %s (%s)\n", d.index, d.name.c_str(), deviceTypeName(d.type));
  std::printf("   driver %s %s, Vulkan %s, vendor 0x%04x device 0x%04x\n", d.driverName.c_str(), d.driverInfo.c_str(),
              vulkanVersionString(d.apiVersion).c_str(), d.vendorId, d.deviceId);
  std::printf("   maxStorageBufferRange %s, maxTexelBufferElements %llu, maxMemoryAllocationSize %s\n",
              sizeText(d.maxStorageBufferRange).c_str(), static_cast<unsigned long long>(d.maxTexelBufferElements),
              sizeText(d.maxMemoryAllocationSize).c_str());
  std::printf("   shared memory %u B, workgroup invocations %u, subgroup %u (ballot %s, shuffle %s, arithmetic %s)\n",
              d.maxComputeSharedMemorySize, d.maxComputeWorkGroupInvocations, d.subgroupSize,
              d.subgroupBallot ? "yes" : "no", d.subgroupShuffle ? "yes" : "no", d.subgroupArithmetic ? "yes" : "no");
  std::printf("   fp16 arithmetic %s, 16-bit storage %s, timestamps %s (%.2f ns), device-local %s\n",
              d.shaderFloat16 ? "yes" : "no", d.storageBuffer16BitAccess ? "yes" : "no", d.timestamps ? "yes" : "no",
              d.timestampPeriodNs, sizeText(d.deviceLocalBytes).c_str());
  std::printf("   --precision fp16: %s\n", d.rgba16fUniformTexelBuffer
                                               ? "yes (fp16 storage, read through R16G16B16A16_SFLOAT texel buffers)"
                                               : "no (no R16G16B16A16_SFLOAT uniform texel buffers)");
  std::printf("   submission: %s\n", d.timelineSemaphore ? "one per frame (timeline semaphores)"
                                                         : "one per graph mark, with fences (no timeline semaphores)");
  std::printf("   kernels: %s%s\n",
              d.preferSharedMemory() ? "shared-memory tiling" : "texel-buffer register blocking (CPU device)",
              d.smallRegisterFile ? ", GEMM tiles halved for a phone GPU's registers" : "");
  if (const std::string why = d.unmetRequirement(); !why.empty()) std::printf("   unusable: it %s\n", why.c_str());
}
}  // namespace

int devicesCommand(int argc, char** argv) {
  Args args("devices", "Lists the Vulkan devices and the limits, features and quirks the runtime reads from each.");
  if (!args.parse(argc, argv, 2)) return 0;
  const auto list = listDevices();
  if (list.empty()) {
    std::fprintf(stderr, "cogstereo devices: no Vulkan device found (install mesa-vulkan-drivers for lavapipe)\n");
    return 1;
  }
  for (const auto& d : list) printDevice(d);
  // The same choice a Context makes (context.cpp), so what is printed is what a command opens.
  const char* request = std::getenv("COGSTEREO_DEVICE");
  try {
    const DeviceInfo& chosen = list[vk::chooseDevice(list, request ? request : "")];
    std::printf("commands open %u: %s (%s)\n", chosen.index, chosen.name.c_str(),
                request ? "COGSTEREO_DEVICE" : "the best usable device");
  } catch (const Error& e) {
    std::printf("commands open none: %s\n", e.what());
  }
  std::string features;
  for (const auto& f : vk::shaderCompilerFeatures()) features += (features.empty() ? "" : ", ") + f;
  std::printf("shader compiler features in this build: %s\n", features.empty() ? "none" : features.c_str());
  return 0;
}

void addDeviceOptions(Args& args) {
  args.option("device", "N|NAME", "device index or name substring (also COGSTEREO_DEVICE)")
      .flag("validation", "enable the Vulkan validation layer (also COGSTEREO_VALIDATION=1)");
}

void addPrecisionOption(Args& args) {
  args.option("precision", "fp32|fp16",
              "how weights and activations are stored between kernels (default fp32); fp16 halves their\n"
              "device memory, and on GPUs with shaderFloat16 the convolutions compute in fp16 as well")
      .option("fp16-arithmetic", "on|off",
              "with --precision fp16: the convolutions in fp16 (on) or fp32 (off); default on where the\n"
              "device is a GPU with shaderFloat16");
}

std::optional<bool> fp16ArithmeticOption(const Args& args) {
  const auto v = args.get("fp16-arithmetic");
  if (!v) return std::nullopt;
  if (precisionOption(args) != Precision::FP16) throw UsageError{"--fp16-arithmetic applies to --precision fp16"};
  if (*v == "on") return true;
  if (*v == "off") return false;
  throw UsageError{"--fp16-arithmetic must be on or off, got '" + *v + "'"};
}

Precision precisionOption(const Args& args) {
  const std::string p = args.get("precision").value_or("fp32");
  if (p == "fp32") return Precision::FP32;
  if (p == "fp16") return Precision::FP16;
  throw UsageError{"--precision must be fp32 or fp16, got '" + p + "'"};
}

ContextOptions contextOptions(const Args& args) {
  ContextOptions o;
  if (auto d = args.get("device")) o.device = *d;
  o.validation = args.has("validation");
  return o;
}

}  // namespace cogstereo::cli
