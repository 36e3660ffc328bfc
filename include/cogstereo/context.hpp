#pragma once
// A Context owns one Vulkan instance and one logical device: everything else is built on it.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace cogstereo {

enum class DeviceType { DiscreteGpu, IntegratedGpu, VirtualGpu, Cpu, Other };
const char* deviceTypeName(DeviceType type);
std::string vulkanVersionString(uint32_t version);  // "1.3.230"

// Every limit, feature and driver quirk the runtime consults, read once from the device.
// Code decides from these fields, never from scattered vendor checks (ncnn's GpuInfo idea).
struct DeviceInfo {
  uint32_t index = 0;  // position in the instance's physical-device list
  std::string name;
  DeviceType type = DeviceType::Other;
  uint32_t vendorId = 0, deviceId = 0, driverId = 0;
  uint32_t apiVersion = 0, driverVersion = 0;
  std::string driverName, driverInfo;
  uint8_t pipelineCacheUuid[16] = {};

  // limits
  uint64_t maxStorageBufferRange = 0;
  uint64_t maxTexelBufferElements = 0;
  uint64_t maxMemoryAllocationSize = 0;
  uint64_t minStorageBufferOffsetAlignment = 0;
  uint64_t minTexelBufferOffsetAlignment = 0;
  uint32_t maxComputeSharedMemorySize = 0;
  uint32_t maxComputeWorkGroupInvocations = 0;
  uint32_t maxComputeWorkGroupCount[3] = {};
  uint32_t maxComputeWorkGroupSize[3] = {};
  uint32_t maxPushConstantsSize = 0;
  uint64_t deviceLocalBytes = 0;  // largest device-local heap

  // features
  uint32_t subgroupSize = 0;
  bool subgroupBasic = false, subgroupBallot = false, subgroupShuffle = false, subgroupArithmetic = false;
  bool shaderFloat16 = false;  // fp16 arithmetic
  bool storageBuffer16BitAccess = false;
  // Vulkan 1.2 timeline semaphores: run() submits a frame once and follows its progress on one.
  bool timelineSemaphore = false;
  bool rgba32fUniformTexelBuffer = false;
  // R16G16B16A16_SFLOAT uniform texel buffers: how fp16 tensors are read (CompileOptions::precision)
  bool rgba16fUniformTexelBuffer = false;
  bool computeQueue = false;
  bool timestamps = false;  // compute queue has timestampValidBits > 0
  // A phone GPU's register file (ARM Mali, Qualcomm Adreno, Imagination PowerVR, or the mobile
  // profile): their drivers halve occupancy or spill past about 64 registers per invocation, so
  // the GEMM tiles hold half the accumulators.
  bool smallRegisterFile = false;
  float timestampPeriodNs = 0.0f;

  // quirks and policies derived from the above
  bool isCpu() const { return type == DeviceType::Cpu; }
  // What every bound range's offset is a multiple of: both offset limits (powers of two, so
  // the larger meets both) and 16 bytes, one vec4.
  uint64_t offsetAlignment() const {
    return std::max<uint64_t>({16, minStorageBufferOffsetAlignment, minTexelBufferOffsetAlignment});
  }
  // Shared-memory tiling pays on GPUs and costs on CPU drivers: on llvmpipe every shared load
  // is a loop over the SIMD lanes and barriers are coroutine switches (docs/design.md §2).
  bool preferSharedMemory() const { return !isCpu(); }
  // Why the runtime cannot use this device (Vulkan 1.1, a compute queue, RGBA32F uniform texel
  // buffers); "" when it can.
  std::string unmetRequirement() const;
};

// All Vulkan devices the loader sees, without creating a logical device.
std::vector<DeviceInfo> listDevices();

struct ContextOptions {
  // Device choice: a decimal index, or a case-insensitive substring of the device name.
  // Empty: COGSTEREO_DEVICE from the environment, else the best GPU, else a CPU device.
  std::string device;
  // Enable VK_LAYER_KHRONOS_validation. Also turned on by COGSTEREO_VALIDATION=1.
  bool validation = false;
  // Validation plus its synchronization checks (VK_EXT_validation_features): a read or write
  // with no barrier ordering it after the dispatch it depends on is reported, which an in-order
  // driver such as lavapipe would otherwise hide. Also turned on by COGSTEREO_VALIDATION=sync.
  bool synchronizationValidation = false;
  // Where the persistent VkPipelineCache lives. Empty: COGSTEREO_CACHE_DIR, else
  // $XDG_CACHE_HOME/cogstereo, else ~/.cache/cogstereo. "none" disables it.
  std::string pipelineCacheDir;
  // The most device memory this Context takes from any one heap, in bytes, as if the device
  // had no more: a small GPU's limits on any driver. 0: COGSTEREO_DEVICE_MEMORY_LIMIT ("512M",
  // "2G"), else the heaps' own sizes. Running out is an ErrorKind::OutOfMemory error naming
  // the request, the heap and what is in use, and leaves the Context usable.
  uint64_t deviceMemoryLimit = 0;
  // How long any wait for the device may take before the run fails (ErrorKind::DeviceLost, and
  // the Context runs nothing more). 0: COGSTEREO_GPU_TIMEOUT, else 600 s, room for one segment
  // of a large graph on a CPU driver.
  double gpuTimeoutSeconds = 0;
};

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const DeviceInfo& device() const;
  bool validationEnabled() const;
  // Messages the validation layer reported (warnings and errors) since creation.
  std::vector<std::string> validationMessages() const;
  // Writes the pipeline cache now (also done on destruction).
  void savePipelineCache();

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace cogstereo
