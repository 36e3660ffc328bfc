#include "vk/allocator.hpp"

#include <algorithm>

#include "vk/check.hpp"
#include "vk/size_text.hpp"

namespace cogstereo::vk {

namespace {
VkDeviceSize alignUp(VkDeviceSize v, VkDeviceSize a) { return (v + a - 1) / a * a; }

// Every range may be bound as a storage buffer, as a texel buffer, and copied to and from.
constexpr VkBufferUsageFlags kBlockUsage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT |
                                           VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                           VK_BUFFER_USAGE_TRANSFER_DST_BIT;

VkBuffer createBlockBuffer(VkDevice device, VkDeviceSize size) {
  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bci.size = size;
  bci.usage = kBlockUsage;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkBuffer buffer = VK_NULL_HANDLE;
  VK_CHECK(vkCreateBuffer(device, &bci, nullptr, &buffer));
  return buffer;
}

bool isOutOfMemory(VkResult r) { return r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY; }
}  // namespace

Allocator::Allocator(VkPhysicalDevice physical, VkDevice device, const DeviceInfo& info, VkDeviceSize heapLimit)
    : device_(device), heapLimit_(heapLimit) {
  vkGetPhysicalDeviceMemoryProperties(physical, &memory_);
  // 256 bytes is the largest offset alignment Vulkan lets a device require, so ranges also suit
  // a plan made for a device profile's stricter alignment (device_profile.hpp) at a few bytes
  // per allocation.
  alignment_ = std::max<VkDeviceSize>(info.offsetAlignment(), kMaxOffsetAlignment);
  maxAllocation_ = info.maxMemoryAllocationSize ? info.maxMemoryAllocationSize : (1ull << 30);
  // Buffers made with the same usage flags accept the same memory types (Vulkan's rule for
  // vkGetBufferMemoryRequirements), so one probe chooses the memory of every block.
  const VkBuffer probe = createBlockBuffer(device_, alignment_);
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(device_, probe, &req);
  vkDestroyBuffer(device_, probe, nullptr);
  for (MemoryUsage usage : {MemoryUsage::Device, MemoryUsage::Staging})
    memoryType_[int(usage)] = chooseMemoryType(req.memoryTypeBits, usage);
}

Allocator::~Allocator() {
  for (auto& b : blocks_)
    if (b) destroyBlock(*b);
}

uint32_t Allocator::chooseMemoryType(uint32_t allowedTypes, MemoryUsage usage) const {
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
  if (fallback < 0)
    throw Error(ErrorKind::Unsupported, std::string("the device has no memory type usable for ") +
                                            (usage == MemoryUsage::Staging ? "staging" : "storage") + " buffers");
  return static_cast<uint32_t>(fallback);
}

VkDeviceSize Allocator::heapReserved(uint32_t heap) const {
  VkDeviceSize bytes = 0;
  for (const auto& b : blocks_)
    if (b && heapOf(b->usage) == heap) bytes += b->size;
  return bytes;
}

VkDeviceSize Allocator::capacity(MemoryUsage usage) const {
  const VkDeviceSize heapBytes = memory_.memoryHeaps[heapOf(usage)].size;
  return heapLimit_ ? std::min(heapBytes, heapLimit_) : heapBytes;
}

std::string Allocator::heapText(MemoryUsage usage) const {
  const uint32_t heap = heapOf(usage);
  const VkMemoryHeap& h = memory_.memoryHeaps[heap];
  std::string s = "heap " + std::to_string(heap) + " (" + sizeText(h.size) +
                  (h.flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT ? ", device-local" : ", host");
  if (heapLimit_ && heapLimit_ < h.size) s += ", limited to " + sizeText(heapLimit_) + " by the device memory limit";
  return s + ")";
}

void Allocator::throwOutOfMemory(VkDeviceSize size, MemoryUsage usage, const std::string& what,
                                 VkResult refused) const {
  const VkDeviceSize held = heapReserved(heapOf(usage));
  std::string message = "out of device memory: " + what + " needs " + sizeText(size) + " from " + heapText(usage) +
                        ", of which this Context holds " + sizeText(held);
  if (refused == VK_SUCCESS)
    message += " and " + sizeText(capacity(usage) - std::min(held, capacity(usage))) + " is free";
  else
    message += std::string(", and vkAllocateMemory failed: ") + resultName(refused);
  throw Error(ErrorKind::OutOfMemory, message);
}

int Allocator::createBlock(VkDeviceSize size, MemoryUsage usage, VkResult& refused) {
  refused = VK_SUCCESS;
  if (heapLimit_ && heapReserved(heapOf(usage)) + size > heapLimit_) return -1;
  auto block = std::make_unique<Block>();
  block->size = size;
  block->usage = usage;
  block->buffer = createBlockBuffer(device_, size);
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(device_, block->buffer, &req);
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  mai.memoryTypeIndex = memoryType_[int(usage)];
  const VkResult r = vkAllocateMemory(device_, &mai, nullptr, &block->memory);
  if (r != VK_SUCCESS) {
    vkDestroyBuffer(device_, block->buffer, nullptr);
    if (!isOutOfMemory(r)) check(r, "vkAllocateMemory");
    refused = r;
    return -1;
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
  checkAllocationSize(size, what);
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
    // A roomy block serves the small requests that follow; where the heap cannot give one, a
    // block of this request's size may still fit.
    const VkDeviceSize exact = std::min(maxAllocation_, alignUp(size, 1 << 20));
    const VkDeviceSize roomy = std::min(maxAllocation_, std::max(kDefaultBlockBytes, exact));
    VkResult refused = VK_SUCCESS;
    bestBlock = createBlock(roomy, usage, refused);
    bestSize = roomy;
    if (bestBlock < 0 && exact < roomy) {
      bestBlock = createBlock(exact, usage, refused);
      bestSize = exact;
    }
    if (bestBlock < 0) throwOutOfMemory(size, usage, what, refused);
    bestOffset = 0;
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

void Allocator::checkAllocationSize(VkDeviceSize size, const std::string& what) const {
  if (size > maxAllocation_)
    throw Error(ErrorKind::OutOfMemory, what + " needs " + sizeText(size) +
                                            " in one range but the device allows at most " + sizeText(maxAllocation_) +
                                            " per allocation (maxMemoryAllocationSize)");
}

Allocation Allocator::allocateBlock(VkDeviceSize size, MemoryUsage usage, const std::string& what) {
  checkAllocationSize(size, what);
  std::lock_guard lock(mutex_);
  VkResult refused = VK_SUCCESS;
  const int index = createBlock(size, usage, refused);
  if (index < 0) throwOutOfMemory(size, usage, what, refused);
  Block& b = *blocks_[static_cast<size_t>(index)];
  b.freeRanges.clear();
  b.used = size;
  return {b.buffer, 0, size, b.mapped, index};
}

VkDeviceSize Allocator::blockBytes(VkBuffer buffer) const {
  std::lock_guard lock(mutex_);
  for (const auto& b : blocks_)
    if (b && b->buffer == buffer) return b->size;
  return 0;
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
