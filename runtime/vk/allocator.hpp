#pragma once
// A sub-allocating device-memory allocator: a few large blocks, each one VkDeviceMemory bound
// to one VkBuffer, carved into aligned ranges. Tensors never get an allocation of their own.
#include <vulkan/vulkan.h>

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "cogstereo/context.hpp"

namespace cogstereo::vk {

enum class MemoryUsage {
  Device,   // what kernels read and write: device-local where the device has it
  Staging,  // host-visible and coherent: uploads and downloads
};

struct Allocation {
  VkBuffer buffer = VK_NULL_HANDLE;  // the block's buffer; the range starts at offset
  VkDeviceSize offset = 0, size = 0;
  void* mapped = nullptr;  // host pointer to the range start when the memory is host-visible
  int block = -1;
  bool valid() const { return block >= 0; }
};

class Allocator {
 public:
  static constexpr VkDeviceSize kDefaultBlockBytes = 64ull << 20;
  static constexpr VkDeviceSize kMaxOffsetAlignment = 256;

  Allocator(VkPhysicalDevice physical, VkDevice device, const DeviceInfo& info);
  ~Allocator();
  Allocator(const Allocator&) = delete;
  Allocator& operator=(const Allocator&) = delete;

  // what: names the request in the error raised when memory runs out.
  Allocation allocate(VkDeviceSize size, MemoryUsage usage, const std::string& what);
  void free(const Allocation& a);

  VkDeviceSize alignment() const { return alignment_; }
  struct Stats {
    size_t blocks = 0;
    VkDeviceSize reservedBytes = 0, usedBytes = 0;
  };
  Stats stats() const;

 private:
  struct Block {
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    MemoryUsage usage = MemoryUsage::Device;
    char* mapped = nullptr;
    std::map<VkDeviceSize, VkDeviceSize> freeRanges;  // offset -> size, coalesced
    VkDeviceSize used = 0;
  };
  int createBlock(VkDeviceSize size, MemoryUsage usage, const std::string& what);
  void destroyBlock(Block& b);
  uint32_t memoryType(uint32_t allowedTypes, MemoryUsage usage) const;

  VkDevice device_;
  VkPhysicalDeviceMemoryProperties memory_{};
  VkDeviceSize alignment_ = 16;
  VkDeviceSize maxAllocation_ = 0;
  std::vector<std::unique_ptr<Block>> blocks_;  // null entries are released blocks
  mutable std::mutex mutex_;
};

}  // namespace cogstereo::vk
