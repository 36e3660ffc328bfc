#include "vk/allocator.hpp"

#include <algorithm>

#include "vk/check.hpp"

namespace cogstereo::vk {

namespace {
VkDeviceSize alignUp(VkDeviceSize v, VkDeviceSize a) { return (v + a - 1) / a * a; }
std::string mib(VkDeviceSize bytes) { return std::to_string((bytes + (1 << 20) - 1) >> 20) + " MiB"; }
}  // namespace

Allocator::Allocator(VkPhysicalDevice physical, VkDevice device, const DeviceInfo& info) : device_(device) {
  vkGetPhysicalDeviceMemoryProperties(physical, &memory_);
  // Every range may be bound as a storage buffer and as a texel buffer. 256 bytes is the largest
  // offset alignment Vulkan lets a device require, so ranges also suit a plan made for a
  // device profile's stricter alignment (device_profile.hpp) at a few bytes per allocation.
  alignment_ = std::max<VkDeviceSize>(info.offsetAlignment(), kMaxOffsetAlignment);
  maxAllocation_ = info.maxMemoryAllocationSize ? info.maxMemoryAllocationSize : (1ull << 30);
}

Allocator::~Allocator() {
  for (auto& b : blocks_)
    if (b) destroyBlock(*b);
}

uint32_t Allocator::memoryType(uint32_t allowedTypes, MemoryUsage usage) const {
  const VkMemoryPropertyFlags required =
      usage == MemoryUsage::Staging ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT : 0;
  const VkMemoryPropertyFlags preferred =
      usage == MemoryUsage::Staging ? VK_MEMORY_PROPERTY_HOST_CACHED_BIT : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
  int fallback = -1;
  for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
    if (!(allowedTypes & (1u << i))) continue;
    const VkMemoryPropertyFlags f = memory_.memoryTypes[i].propertyFlags;
    if ((f & required) != required) continue;
    if ((f & preferred) == preferred) return i;
    if (fallback < 0) fallback = static_cast<int>(i);
  }
  if (fallback < 0) throw Error(ErrorKind::Unsupported, "the device has no memory type usable for this buffer");
  return static_cast<uint32_t>(fallback);
}

int Allocator::createBlock(VkDeviceSize size, MemoryUsage usage, const std::string& what) {
  auto block = std::make_unique<Block>();
  block->size = size;
  block->usage = usage;
  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bci.size = size;
  bci.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
              VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VK_CHECK(vkCreateBuffer(device_, &bci, nullptr, &block->buffer));
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(device_, block->buffer, &req);
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  try {
    mai.memoryTypeIndex = memoryType(req.memoryTypeBits, usage);
  } catch (...) {
    vkDestroyBuffer(device_, block->buffer, nullptr);
    throw;
  }
  VkResult r = vkAllocateMemory(device_, &mai, nullptr, &block->memory);
  if (r != VK_SUCCESS) {
    vkDestroyBuffer(device_, block->buffer, nullptr);
    throw Error(ErrorKind::OutOfMemory,
                "out of device memory: a block of " + mib(size) + " for " + what + " failed (" + resultName(r) + ")");
  }
  VkResult bound = vkBindBufferMemory(device_, block->buffer, block->memory, 0);
  if (bound != VK_SUCCESS) {
    destroyBlock(*block);
    check(bound, "vkBindBufferMemory");
  }
  // Only coherent memory is written through the mapping; other memory goes through staging.
  const VkMemoryPropertyFlags flags = memory_.memoryTypes[mai.memoryTypeIndex].propertyFlags;
  if ((flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) && (flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)) {
    void* p = nullptr;
    const VkResult mapped = vkMapMemory(device_, block->memory, 0, VK_WHOLE_SIZE, 0, &p);
    if (mapped != VK_SUCCESS) {
      destroyBlock(*block);
      check(mapped, "vkMapMemory");
    }
    block->mapped = static_cast<char*>(p);
  }
  block->freeRanges[0] = size;
  for (size_t i = 0; i < blocks_.size(); ++i)
    if (!blocks_[i]) {
      blocks_[i] = std::move(block);
      return static_cast<int>(i);
    }
  blocks_.push_back(std::move(block));
  return static_cast<int>(blocks_.size() - 1);
}

void Allocator::destroyBlock(Block& b) {
  if (b.mapped) vkUnmapMemory(device_, b.memory);
  vkDestroyBuffer(device_, b.buffer, nullptr);
  vkFreeMemory(device_, b.memory, nullptr);
}

Allocation Allocator::allocate(VkDeviceSize size, MemoryUsage usage, const std::string& what) {
  if (size == 0) size = alignment_;
  size = alignUp(size, alignment_);
  if (size > maxAllocation_)
    throw Error(ErrorKind::OutOfMemory, what + " needs " + mib(size) + " in one range but the device allows at most " +
                                            mib(maxAllocation_) + " per allocation (maxMemoryAllocationSize)");
  std::lock_guard lock(mutex_);
  // Best fit over every block of this usage; a new block only when none has room.
  int bestBlock = -1;
  VkDeviceSize bestOffset = 0, bestSize = ~VkDeviceSize(0);
  for (size_t i = 0; i < blocks_.size(); ++i) {
    if (!blocks_[i] || blocks_[i]->usage != usage) continue;
    for (const auto& [off, len] : blocks_[i]->freeRanges)
      if (len >= size && len < bestSize) {
        bestBlock = static_cast<int>(i);
        bestOffset = off;
        bestSize = len;
      }
  }
  if (bestBlock < 0) {
    const VkDeviceSize blockSize = std::min(maxAllocation_, std::max(kDefaultBlockBytes, alignUp(size, 1 << 20)));
    bestBlock = createBlock(blockSize, usage, what);
    bestOffset = 0;
    bestSize = blockSize;
  }
  Block& b = *blocks_[bestBlock];
  b.freeRanges.erase(bestOffset);
  if (bestSize > size) b.freeRanges[bestOffset + size] = bestSize - size;
  b.used += size;
  Allocation a;
  a.buffer = b.buffer;
  a.offset = bestOffset;
  a.size = size;
  a.mapped = b.mapped ? b.mapped + bestOffset : nullptr;
  a.block = bestBlock;
  return a;
}

void Allocator::free(const Allocation& a) {
  if (!a.valid()) return;
  std::lock_guard lock(mutex_);
  Block& b = *blocks_.at(a.block);
  auto [it, inserted] = b.freeRanges.emplace(a.offset, a.size);
  b.used -= a.size;
  // Coalesce with the neighbours so large ranges come back.
  auto next = std::next(it);
  if (next != b.freeRanges.end() && it->first + it->second == next->first) {
    it->second += next->second;
    b.freeRanges.erase(next);
  }
  if (it != b.freeRanges.begin()) {
    auto prev = std::prev(it);
    if (prev->first + prev->second == it->first) {
      prev->second += it->second;
      b.freeRanges.erase(it);
    }
  }
  if (b.used == 0) {  // give empty blocks back so a closed model releases its memory
    destroyBlock(b);
    blocks_[a.block].reset();
  }
}

Allocator::Stats Allocator::stats() const {
  std::lock_guard lock(mutex_);
  Stats s;
  for (const auto& b : blocks_) {
    if (!b) continue;
    ++s.blocks;
    s.reservedBytes += b->size;
    s.usedBytes += b->used;
  }
  return s;
}

}  // namespace cogstereo::vk
