#pragma once
// A sub-allocating device-memory allocator: a few large blocks, each one VkDeviceMemory bound
// to one VkBuffer, carved into aligned ranges. Tensors never get an allocation of their own.
// A heap limit (ContextOptions::deviceMemoryLimit) makes each memory heap act as if it held no
// more than that, so that a small device's exhaustion can be tried on any driver.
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

  // heapLimit: the most bytes this allocator reserves from any one heap; 0: no limit of its own.
  Allocator(VkPhysicalDevice physical, VkDevice device, const DeviceInfo& info, VkDeviceSize heapLimit);
  ~Allocator();
  Allocator(const Allocator&) = delete;
  Allocator& operator=(const Allocator&) = delete;

  // what: names the request in the error raised when memory runs out, which also names the
  // heap, its size and limit, and what this allocator holds of it.
  Allocation allocate(VkDeviceSize size, MemoryUsage usage, const std::string& what);
  void free(const Allocation& a);
  // A block of exactly size bytes, one VkBuffer of its own, returned as one range. The warm-up's
  // helper devices mirror another device's blocks with these (graph/compile_ahead.hpp).
  Allocation allocateBlock(VkDeviceSize size, MemoryUsage usage, const std::string& what);
  // The size of the block whose buffer this is; 0 for a buffer of no block of this allocator.
  VkDeviceSize blockBytes(VkBuffer buffer) const;

  VkDeviceSize alignment() const { return alignment_; }
  struct Stats {
    size_t blocks = 0;
    VkDeviceSize reservedBytes = 0, usedBytes = 0;
  };
  Stats stats() const;
  // What a heap may hold for this usage's memory: its size, or the heap limit when smaller.
  VkDeviceSize capacity(MemoryUsage usage) const;
  // Names the heap that usage's memory comes from, with its size and any limit.
  std::string heapText(MemoryUsage usage) const;
  // Whether staging memory comes from the device memory's heap (CPU drivers, UMA GPUs).
  bool stagingInDeviceHeap() const { return heapOf(MemoryUsage::Staging) == heapOf(MemoryUsage::Device); }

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
  // A new block's index, or -1 when the heap cannot give it: over the limit (refused stays
  // VK_SUCCESS) or refused by the driver (refused says how).
  int createBlock(VkDeviceSize size, MemoryUsage usage, VkResult& refused);
  void checkAllocationSize(VkDeviceSize size, const std::string& what) const;  // within maxMemoryAllocationSize
  void destroyBlock(Block& b);
  uint32_t chooseMemoryType(uint32_t allowedTypes, MemoryUsage usage) const;
  uint32_t heapOf(MemoryUsage usage) const { return memory_.memoryTypes[memoryType_[int(usage)]].heapIndex; }
  VkDeviceSize heapReserved(uint32_t heap) const;
  [[noreturn]] void throwOutOfMemory(VkDeviceSize size, MemoryUsage usage, const std::string& what,
                                     VkResult refused) const;

  VkDevice device_;
  VkPhysicalDeviceMemoryProperties memory_{};
  VkDeviceSize alignment_ = 16;
  VkDeviceSize maxAllocation_ = 0;
  VkDeviceSize heapLimit_ = 0;
  uint32_t memoryType_[2] = {};                 // per MemoryUsage, chosen once: every block buffer has the same usage
  std::vector<std::unique_ptr<Block>> blocks_;  // null entries are released blocks
  mutable std::mutex mutex_;
};

}  // namespace cogstereo::vk
